#include "indexer/core/gnuplot_chart.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace textile {
namespace fs = std::filesystem;
namespace {

// A gnuplot double-quoted string ("\" and "\\" are its escapes).
std::string Quote(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c == '\n' ? ' ' : c;
  }
  return out + "\"";
}

std::string Number(double v) {
  if (!std::isfinite(v)) return "NaN";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", v);
  return buffer;
}

std::string Colour(int index, int position) { return ChartColour(index >= 0 ? index : position); }

// Runs gnuplot on a script; returns its stderr. Throws when it cannot start or exits non-zero.
std::string RunGnuplot(const fs::path& script) {
  const char* env = std::getenv("TEXTILE_GNUPLOT");
  const std::string program = env && *env ? env : "gnuplot";
  int pipe_fd[2];
  if (pipe(pipe_fd) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    dup2(pipe_fd[1], STDERR_FILENO);
    dup2(pipe_fd[1], STDOUT_FILENO);
    close(pipe_fd[0]);
    close(pipe_fd[1]);
    execlp(program.c_str(), program.c_str(), script.c_str(), static_cast<char*>(nullptr));
    std::fprintf(stderr, "cannot run '%s': %s (install Debian's gnuplot-nox)\n", program.c_str(),
                 std::strerror(errno));
    _exit(127);
  }
  close(pipe_fd[1]);
  std::string messages;
  char buffer[4096];
  for (ssize_t n; (n = read(pipe_fd[0], buffer, sizeof buffer)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    messages.append(buffer, size_t(n));
  }
  close(pipe_fd[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("gnuplot failed on " + script.string() + ": " + messages);
  return messages;
}

}  // namespace

std::string ChartColour(int index) {
  static const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                   "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return kPalette[((index % 10) + 10) % 10];
}

std::string ChartScript(const Chart& chart, const fs::path& png) {
  std::ostringstream s;
  s << "# " << png.filename().string() << ": written by textile (indexer/core/gnuplot_chart.cc); "
    << "run `gnuplot " << fs::path(png).replace_extension(".gp").filename().string()
    << "` to redraw\n";
  // noenhanced: names such as leung_malik/albedo are printed as written (no subscripts).
  s << "set terminal pngcairo size " << chart.width << "," << chart.height
    << " noenhanced font \"DejaVu Sans,11\"\n";
  s << "set output " << Quote(png.string()) << "\n";
  s << "set title " << Quote(chart.title) << " font \",13\"\n";
  s << "set xlabel " << Quote(chart.x_label) << "\nset ylabel " << Quote(chart.y_label) << "\n";
  s << "set grid lc rgb \"#dddddd\"\nset key " << chart.key << " box opaque\n";
  s << "set datafile missing NaN\n";
  if (!chart.y2_label.empty())
    s << "set y2label " << Quote(chart.y2_label) << "\nset ytics nomirror\nset y2tics\n";
  if (chart.log_x) s << "set logscale x\n";
  if (chart.log_y) s << "set logscale y\n";
  if (chart.x_range)
    s << "set xrange [" << Number(chart.x_range->first) << ":" << Number(chart.x_range->second)
      << "]\n";
  if (chart.y_range)
    s << "set yrange [" << Number(chart.y_range->first) << ":" << Number(chart.y_range->second)
      << "]\n";
  int vertical = 0;  // labels of successive vertical markers step down so close ones stay legible
  for (const ChartMarker& m : chart.markers) {
    const std::string colour = m.colour >= 0 ? ChartColour(m.colour) : "#000000";
    if (m.horizontal) {
      s << "set arrow from graph 0, first " << Number(m.x) << " to graph 1, first " << Number(m.x)
        << " nohead lw 1.5 dt 2 lc rgb \"" << colour << "\"\n";
      if (!m.label.empty())
        s << "set label " << Quote(m.label) << " at graph 0.01, first " << Number(m.x)
          << " left offset 0,char 0.5 tc rgb \"" << colour << "\" font \",9\"\n";
      continue;
    }
    s << "set arrow from " << Number(m.x) << ", graph 0 to " << Number(m.x)
      << ", graph 1 nohead lw 1.5 dt 2 lc rgb \"" << colour << "\"\n";
    if (!m.label.empty())
      s << "set label " << Quote(m.label) << " at " << Number(m.x) << ", graph "
        << Number(0.98 - 0.24 * (vertical % 4)) << " rotate by 90 right offset char -0.7,0 tc rgb \""
        << colour << "\" font \",9\"\n";
    ++vertical;
  }
  std::vector<std::string> terms;
  for (size_t i = 0; i < chart.series.size(); ++i) {
    const ChartSeries& series = chart.series[i];
    if (series.x.empty()) continue;
    const std::string block = "$d" + std::to_string(i);
    s << block << " << EOD\n";
    for (size_t k = 0; k < series.x.size(); ++k) {
      s << Number(series.x[k]) << " " << Number(series.y[k]);
      if (!series.labels.empty()) s << " " << Quote(series.labels[k]);
      s << "\n";
    }
    s << "EOD\n";
    const std::string colour = Colour(series.colour, int(i));
    const int point_type = series.point_type >= 0 ? series.point_type : 1 + int(i % 13);
    std::ostringstream t;
    t << block << " using 1:2" << (series.right_axis ? " axes x1y2" : "") << " with "
      << (series.style == SeriesStyle::kLines    ? "lines"
          : series.style == SeriesStyle::kPoints ? "points"
                                                 : "linespoints")
      << " lc rgb \"" << colour << "\" lw " << series.width;
    if (series.style != SeriesStyle::kLines) t << " pt " << point_type << " ps 1.2";
    if (series.dashed) t << " dt 2";
    t << (series.name.empty() ? " notitle" : " title " + Quote(series.name));
    terms.push_back(t.str());
    if (!series.labels.empty())
      terms.push_back(block + " using 1:2:3" + (series.right_axis ? " axes x1y2" : "") +
                      " with labels left offset char 0.6,0.4 font \",8\" tc rgb \"" + colour +
                      "\" notitle");
  }
  if (terms.empty()) {
    s << "set xrange [0:1]\nset yrange [0:1]\nset label \"no data\" at graph 0.5, graph 0.5 "
         "center\nplot 2 notitle\n";
  } else {
    s << "plot ";
    for (size_t i = 0; i < terms.size(); ++i) s << (i ? ", \\\n     " : "") << terms[i];
    s << "\n";
  }
  s << "unset output\n";
  return s.str();
}

void WriteChart(const Chart& chart, const fs::path& png) {
  for (const ChartSeries& series : chart.series) {
    if (series.x.size() != series.y.size() ||
        (!series.labels.empty() && series.labels.size() != series.x.size()))
      throw std::invalid_argument("chart '" + chart.title + "', series '" + series.name +
                                  "': x, y and labels differ in length");
  }
  const fs::path script = fs::path(png).replace_extension(".gp");
  {
    std::ofstream out(script);
    out << ChartScript(chart, png);
    if (!out) throw std::runtime_error("cannot write " + script.string());
  }
  RunGnuplot(script);
  std::error_code ec;
  if (fs::file_size(png, ec) == 0 || ec)
    throw std::runtime_error("gnuplot wrote no image for chart '" + chart.title + "' (" +
                             png.string() + ")");
}

}  // namespace textile
