#include "indexer/core/gnuplot_chart.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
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

// The range of the finite values (positive ones on a log axis) with `pad` of its span more on
// each side, measured in decades on a log axis; nullopt without such values (gnuplot autoscales).
std::optional<std::pair<double, double>> PaddedRange(const std::vector<double>& values, bool log,
                                                     double pad) {
  double lo = INFINITY, hi = -INFINITY;
  for (double v : values) {
    if (!std::isfinite(v) || (log && v <= 0)) continue;
    lo = std::min(lo, log ? std::log10(v) : v);
    hi = std::max(hi, log ? std::log10(v) : v);
  }
  if (lo > hi) return std::nullopt;
  const double margin = hi > lo ? pad * (hi - lo) : std::max(0.5 * std::abs(lo), 0.5);
  lo -= margin;
  hi += margin;
  if (log) return std::pair{std::pow(10.0, lo), std::pow(10.0, hi)};
  return std::pair{lo, hi};
}

// "set xtics (...)" at `tics`, or where none are given and a log axis spans less than 2.5
// decades, at 1, 2 and 5 times its powers of ten (less than one decade: 1, 1.5, 2, 3, 4, 5, 7).
void SetTics(std::ostringstream& s, const char* axis, std::vector<double> tics, bool log,
             const std::optional<std::pair<double, double>>& range) {
  const double decades = range && range->first > 0 ? std::log10(range->second / range->first) : 9;
  if (tics.empty() && log && decades < 2.5) {
    const std::vector<double> steps =
        decades < 1 ? std::vector<double>{1, 1.5, 2, 3, 4, 5, 7} : std::vector<double>{1, 2, 5};
    for (int e = int(std::floor(std::log10(range->first)));
         e <= int(std::ceil(std::log10(range->second))); ++e)
      for (double m : steps) {
        const double v = m * std::pow(10.0, e);
        if (v >= range->first && v <= range->second) tics.push_back(v);
      }
  }
  if (tics.empty()) return;
  s << "set " << axis << "tics (";
  for (size_t i = 0; i < tics.size(); ++i) s << (i ? ", " : "") << Number(tics[i]);
  s << ")\n";
}

void SetRange(std::ostringstream& s, const char* axis,
              const std::optional<std::pair<double, double>>& range) {
  if (range)
    s << "set " << axis << "range [" << Number(range->first) << ":" << Number(range->second)
      << "]\n";
}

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
  // The key: samples first, text left-justified after them, the box narrowed by a tenth of the
  // longest entry (gnuplot's width estimate of long names is generous, of short ones tight).
  size_t longest = 0;
  for (const ChartSeries& series : chart.series) longest = std::max(longest, series.name.size());
  for (const ChartMarker& m : chart.markers) longest = std::max(longest, m.label.size());
  for (const std::string& note : chart.key_notes) longest = std::max(longest, note.size());
  s << "set grid lc rgb \"#dddddd\"\nset key " << chart.key << " box opaque Left reverse width "
    << 1 - int(longest / 10);
  if (!chart.key_title.empty()) s << " title " << Quote(chart.key_title);
  s << "\n";
  s << "set datafile missing NaN\n";
  if (!chart.y2_label.empty())
    s << "set y2label " << Quote(chart.y2_label) << "\nset ytics nomirror\nset y2tics\n";
  if (chart.log_x) s << "set logscale x\n";
  if (chart.log_y) s << "set logscale y\n";
  std::vector<double> xs, ys;
  for (const ChartSeries& series : chart.series) {
    xs.insert(xs.end(), series.x.begin(), series.x.end());
    if (!series.right_axis) ys.insert(ys.end(), series.y.begin(), series.y.end());
  }
  const auto x_range = chart.x_range ? chart.x_range : PaddedRange(xs, chart.log_x, 0.03);
  const auto y_range = chart.y_range ? chart.y_range : PaddedRange(ys, chart.log_y, 0.03);
  SetRange(s, "x", x_range);
  SetRange(s, "y", y_range);
  SetTics(s, "x", chart.x_tics, chart.log_x, x_range);
  SetTics(s, "y", {}, chart.log_y, y_range);
  std::vector<std::string> terms, marker_entries;  // the markers' key entries after the series'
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
      << ", graph 1 nohead lw 1.2 dt 2 lc rgb \"" << colour << "\"\n";
    if (!m.label.empty())
      marker_entries.push_back("keyentry with lines lw 1.2 dt 2 lc rgb \"" + colour +
                               "\" title " + Quote(m.label));
  }
  for (size_t i = 0; i < chart.series.size(); ++i) {
    const ChartSeries& series = chart.series[i];
    if (series.x.empty() && series.name.empty()) continue;
    const std::string block = series.x.empty() ? "keyentry" : "$d" + std::to_string(i);
    if (!series.x.empty()) s << block << " << EOD\n";
    for (size_t k = 0; k < series.x.size(); ++k) {
      s << Number(series.x[k]) << " " << Number(series.y[k]);
      if (!series.labels.empty()) s << " " << Quote(series.labels[k]);
      s << "\n";
    }
    if (!series.x.empty()) s << "EOD\n";
    const std::string colour = Colour(series.colour, int(i));
    const int point_type = series.point_type >= 0 ? series.point_type : 1 + int(i % 13);
    std::ostringstream t;
    t << block << (series.x.empty() ? "" : " using 1:2") << (series.right_axis ? " axes x1y2" : "")
      << " with "
      << (series.style == SeriesStyle::kLines    ? "lines"
          : series.style == SeriesStyle::kPoints ? "points"
                                                 : "linespoints")
      << " lc rgb \"" << colour << "\" lw " << series.width;
    if (series.style != SeriesStyle::kLines)
      t << " pt " << point_type << " ps " << Number(series.point_size);
    if (series.dashed) t << " dt 2";
    t << (series.name.empty() ? " notitle" : " title " + Quote(series.name));
    terms.push_back(t.str());
    if (!series.labels.empty() && !series.x.empty())
      terms.push_back(block + " using 1:2:3" + (series.right_axis ? " axes x1y2" : "") +
                      (series.labels_left ? " with labels right offset char -0.6,0.5"
                                          : " with labels left offset char 0.6,0.5") +
                      " font \",8\" tc rgb \"" + colour + "\" notitle");
  }
  terms.insert(terms.end(), marker_entries.begin(), marker_entries.end());
  for (const std::string& note : chart.key_notes)  // an invisible sample: text only
    terms.push_back("keyentry with points pt -1 lc rgb \"#ffffff\" title " + Quote(note));
  const bool drawn = std::any_of(chart.series.begin(), chart.series.end(),
                                 [](const ChartSeries& series) { return !series.x.empty(); });
  if (!drawn) {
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
