#include "query/eval/labelled_set.h"

#include <time.h>

#include <algorithm>
#include <fstream>
#include <mutex>
#include <regex>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "indexer/core/parallel_for.h"
#include "indexer/core/progress_reporter.h"
#include "indexer/core/sample_error.h"
#include "indexer/io/catalogue.h"
#include "indexer/io/diligent_format.h"
#include "indexer/photometric/surface_from_path.h"

namespace textile::eval {
namespace fs = std::filesystem;
using features::DataType;
using features::FeatureVector;

double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

std::vector<FeatureVector> Featuriser::operator()(const Surface& surface) const {
  const std::vector<DataType> data = features::FeatureExtractor::AvailableDataTypes(surface);
  return extractor.Extract(surface, data, methods);
}

std::map<std::string, double> Featuriser::TimeTables(const Surface& surface) const {
  std::map<std::string, double> out;
  for (DataType data : features::FeatureExtractor::AvailableDataTypes(surface)) {
    for (features::Method method : methods) {
      const double start = ThreadCpuMs();
      extractor.Extract(surface, std::span(&data, 1), std::span(&method, 1));
      out[features::ToString(method) + "/" + features::ToString(data)] = ThreadCpuMs() - start;
    }
  }
  const std::vector<DataType> available = features::FeatureExtractor::AvailableDataTypes(surface);
  for (const auto& [name, tables] : groups) {
    std::map<DataType, std::vector<features::Method>> by_data;
    for (const auto& [data, method] : tables) by_data[data].push_back(method);
    bool complete = true;
    for (const auto& entry : by_data)
      complete &= std::find(available.begin(), available.end(), entry.first) != available.end();
    if (!complete) continue;
    const double start = ThreadCpuMs();
    for (const auto& [data, methods] : by_data)
      extractor.Extract(surface, std::span(&data, 1), methods);
    out[name] = ThreadCpuMs() - start;
  }
  return out;
}

void ParallelFor(size_t n, int threads, const std::string& what,
                 const std::function<bool(size_t)>& fn) {
  std::mutex progress_mutex;
  ProgressReporter progress(what, int64_t(n));
  textile::ParallelFor(n, threads, [&](size_t i) {
    const bool ok = fn(i);
    if (what.empty()) return;
    std::lock_guard lock(progress_mutex);
    progress.Add(!ok);
    progress.MaybePrint();
  });
  if (n > 1 && !what.empty()) progress.PrintNow();
}

std::vector<Item> RunJobs(const std::vector<Job>& jobs, int threads, const std::string& what,
                          std::vector<std::string>* errors) {
  std::vector<std::vector<Item>> out(jobs.size());
  std::vector<std::string> failed(jobs.size());
  ParallelFor(jobs.size(), threads, what, [&](size_t i) {
    try {
      out[i] = jobs[i]();
      return true;
    } catch (const std::exception& e) {
      failed[i] = e.what();
      return false;
    }
  });
  std::vector<Item> items;
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (!failed[i].empty()) {
      errors->push_back(failed[i]);
      continue;
    }
    for (Item& item : out[i]) items.push_back(std::move(item));
  }
  return items;
}

Item MakeItem(std::string id, int label, const Surface& surface, const Featuriser& featuriser,
              bool timed) {
  Item item;
  item.id = std::move(id);
  item.label = label;
  item.features = featuriser(surface);
  if (timed) item.extract_ms = featuriser.TimeTables(surface);
  return item;
}

namespace {

std::vector<fs::path> SortedEntries(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// Calls fn(class folder, file, label) for every `every`-th file (the first, then every
// every-th in name order) of every class folder under root, adding the folders to set.classes.
void ForEachClassFile(const fs::path& root, LabelledSet& set, int every,
                      const std::function<void(const fs::path&, const fs::path&, int)>& fn) {
  if (!fs::is_directory(root)) throw std::runtime_error(root.string() + ": not a directory");
  if (every < 1) throw std::invalid_argument("subsample step must be >= 1");
  for (const fs::path& dir : SortedEntries(root)) {
    if (!fs::is_directory(dir)) continue;
    const int label = int(set.classes.size());
    set.classes.push_back(dir.filename().string());
    const std::vector<fs::path> files = SortedEntries(dir);
    for (size_t i = 0; i < files.size(); i += size_t(every)) fn(dir, files[i], label);
  }
}

// The first `timed` jobs get timed items.
bool Timed(size_t job, const LoadOptions& options) { return int(job) < options.timed_items; }

}  // namespace

LabelledSet LoadBrodatz(const fs::path& root, const Featuriser& featuriser,
                        const LoadOptions& options) {
  LabelledSet set{"brodatz-rotated", {}, {}, false, {}};
  const std::regex name(R"((.+)\.(\d{3})\.tiff?)");
  const int tile = options.tile;
  std::vector<Job> jobs;
  ForEachClassFile(root, set, options.every, [&](const fs::path& dir, const fs::path& file, int label) {
    std::smatch m;
    const std::string fname = file.filename().string();
    if (!std::regex_match(fname, m, name)) return;
    const bool rotated = std::stoi(m[2]) != 0;
    const bool timed = Timed(jobs.size(), options);
    jobs.push_back([=, &featuriser, &options] {
      const std::string id = dir.filename().string() + "/" + file.stem().string();
      const Surface whole = photometric::SurfaceFromPath(file, id);
      cv::Mat pixels;  // the scan as stored, to write tiles of the same values
      if (!options.tiles_dir.empty()) pixels = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
      std::vector<Item> tiles;
      for (int y = 0; y + tile <= whole.height_px(); y += tile) {
        for (int x = 0; x + tile <= whole.width(); x += tile) {
          Surface s;
          s.id = id + "/" + std::to_string(y / tile) + "_" + std::to_string(x / tile);
          const cv::Rect roi(x, y, tile, tile);
          s.albedo = whole.albedo(roi).clone();
          s.mask = whole.mask(roi).clone();
          Item item = MakeItem(s.id, label, s, featuriser, timed && tiles.empty());
          item.gallery = !rotated;
          item.query = rotated;
          if (!pixels.empty()) {
            item.source = options.tiles_dir / dir.filename() /
                          (file.stem().string() + "_" + std::to_string(y / tile) + "_" +
                           std::to_string(x / tile) + ".png");
            fs::create_directories(item.source.parent_path());
            if (!cv::imwrite(item.source.string(), pixels(roi)))
              throw SampleError(s.id, "cannot write " + item.source.string());
          }
          tiles.push_back(std::move(item));
        }
      }
      if (tiles.empty()) throw SampleError(id, "smaller than one tile");
      return tiles;
    });
  });
  set.items = RunJobs(jobs, options.threads, options.progress_name + " brodatz images",
                      &set.errors);
  return set;
}

LabelledSet LoadClassFolders(const std::string& name, const fs::path& root,
                             const Featuriser& featuriser, const LoadOptions& options) {
  LabelledSet set{name, {}, {}, true, {}};
  std::vector<Job> jobs;
  ForEachClassFile(root, set, options.every, [&](const fs::path& dir, const fs::path& file, int label) {
    if (!io::IsImageFile(file)) return;
    const bool timed = Timed(jobs.size(), options);
    jobs.push_back([=, &featuriser] {
      const std::string id = dir.filename().string() + "/" + file.stem().string();
      Item item = MakeItem(id, label, photometric::SurfaceFromPath(file, id), featuriser, timed);
      item.source = file;
      return std::vector<Item>{std::move(item)};
    });
  });
  set.items = RunJobs(jobs, options.threads, options.progress_name + " " + name + " images",
                      &set.errors);
  return set;
}

LabelledSet LoadCatalogue(const fs::path& manifest, const Featuriser& featuriser,
                          const LoadOptions& options) {
  io::CatalogueOptions catalogue_options;
  catalogue_options.allow_outside_root = options.allow_outside_root;
  const io::Catalogue catalogue = io::ReadCatalogue(manifest, catalogue_options);
  const std::string name = manifest.filename() == "manifest.jsonl"
                               ? fs::absolute(manifest).parent_path().filename().string()
                               : manifest.stem().string();
  LabelledSet set{name, {}, {}, true, {}};
  for (const io::CatalogueIssue& issue : catalogue.issues)
    set.errors.push_back(manifest.string() + " line " + std::to_string(issue.line) + ": " +
                         issue.cause);
  std::map<std::string, int> labels;
  std::vector<Job> jobs;
  for (const io::CatalogueEntry& entry : catalogue.entries) {
    if (entry.class_name.empty()) {
      set.errors.push_back("sample '" + entry.id +
                           "': no class in the manifest (needed to judge rankings)");
      continue;
    }
    const auto [it, added] = labels.emplace(entry.class_name, int(set.classes.size()));
    if (added) set.classes.push_back(entry.class_name);
    const int label = it->second;
    const bool timed = Timed(jobs.size(), options);
    jobs.push_back([=, &featuriser, &options] {
      const double start = ThreadCpuMs();
      const Surface surface =
          photometric::SurfaceFromPath(entry.path, entry.id, options.reconstruct);
      const double read_ms = ThreadCpuMs() - start;
      Item item = MakeItem(entry.id, label, surface, featuriser, timed);
      if (surface.has_geometry) item.reconstruct_ms = read_ms;
      item.source = entry.path;
      return std::vector<Item>{std::move(item)};
    });
  }
  set.items = RunJobs(jobs, options.threads, options.progress_name + " " + set.name + " samples",
                      &set.errors);
  return set;
}

void WriteReplaySet(const LabelledSet& set, const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path root = fs::weakly_canonical(dir);
  std::vector<fs::path> paths;  // each item's file inside dir
  std::map<fs::path, std::string> owner;
  for (const Item& item : set.items) {
    if (item.source.empty())
      throw SampleError(item.id, "no file to replay (an in-memory sample)");
    fs::path path = fs::absolute(item.source).lexically_normal();
    if (!io::IsInsideRoot(path, root)) {  // copied to DIR/CLASS/FILENAME
      const fs::path copy = root / set.classes[item.label] / item.source.filename();
      if (const auto [it, added] = owner.emplace(copy, item.id); !added)
        throw SampleError(item.id, "file name " + copy.string() + " taken by '" + it->second + "'");
      fs::create_directories(copy.parent_path());
      fs::copy(item.source, copy,
               fs::copy_options::overwrite_existing | fs::copy_options::recursive);
      path = copy;
    }
    paths.push_back(path);
  }
  for (const bool gallery : {true, false}) {
    const fs::path manifest = root / (gallery ? "gallery.jsonl" : "queries.jsonl");
    std::ofstream out(manifest);
    for (size_t i = 0; i < set.items.size(); ++i) {
      const Item& item = set.items[i];
      if (gallery ? !item.gallery : !item.query) continue;
      out << nlohmann::json{{"id", item.id},
                            {"path", fs::relative(paths[i], root).string()},
                            {"class", set.classes[item.label]}}
                 .dump()
          << "\n";
    }
    if (!out) throw std::runtime_error("cannot write " + manifest.string());
  }
}

}  // namespace textile::eval
