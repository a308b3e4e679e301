#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "indexer/core/surface.h"
#include "indexer/features/feature_extractor.h"
#include "indexer/photometric/reconstruct.h"

namespace textile::eval {

// A labelled retrieval set with every sample's feature vectors (the indexer's own
// features::FeatureExtractor on surfaces read the way textile-features and textile-index read
// them), the input of textile-fusion-study and textile-eval.

struct Item {
  std::string id;
  int label = 0;
  bool gallery = true;
  bool query = true;
  std::vector<features::FeatureVector> features;  // extractor order (data type, then method)
  // The file or directory a client would upload or index for this item (a Brodatz tile is
  // written out only when LoadOptions::tiles_dir is set); empty for in-memory samples.
  std::filesystem::path source;
  double reconstruct_ms = 0;  // CPU time of photometric stereo + integration (0: a plain image)
  // CPU ms of extracting each table alone ("method/data"), measured on the first
  // LoadOptions::timed_items items only (empty on the others).
  std::map<std::string, double> extract_ms;
};

// One evaluation protocol: queries are ranked against the gallery; with exclude_self the two
// are the same items and a query is left out of its own ranking.
struct LabelledSet {
  std::string name;
  std::vector<std::string> classes;
  std::vector<Item> items;
  bool exclude_self = true;
  std::vector<std::string> errors;  // samples left out ("sample 'ID': cause")
};

// CPU time of the calling thread in milliseconds (CLOCK_THREAD_CPUTIME_ID): timings that other
// processes on a loaded machine do not inflate, as long as the work runs on this thread (call
// cv::setNumThreads(1) first so OpenCV's loops run inline).
double ThreadCpuMs();

// The extractor with the methods a study needs.
struct Featuriser {
  features::FeatureExtractor extractor;
  std::vector<features::Method> methods{features::kAllMethods.begin(),
                                        features::kAllMethods.end()};

  // Groups of tables timed together as well (a fused ranking's, extracted in one pass per data
  // type so the FFTs are shared), by name; skipped where the surface lacks a data type.
  std::map<std::string, std::vector<std::pair<features::DataType, features::Method>>> groups{};

  std::vector<features::FeatureVector> operator()(const Surface& surface) const;
  // CPU ms of each (method, data) table extracted on its own from the surface ("method/data"),
  // and of each group.
  std::map<std::string, double> TimeTables(const Surface& surface) const;
};

struct LoadOptions {
  int threads = 1;
  int timed_items = 0;  // items whose per-table extraction is timed (Item::extract_ms)
  photometric::ReconstructOptions reconstruct;  // photometric directories of a catalogue
  bool allow_outside_root = false;
  int tile = 128;  // Brodatz tile side (px)
  // Subsampling of the folder sets (Brodatz, KTH-TIPS): every `every`-th file of each class
  // folder in name order, the first always (Brodatz: its 0 deg scan, the gallery).
  int every = 1;
  // Brodatz: write every tile as DIR/TEXTURE/NAME.ANGLE_ROW_COL.png (8-bit grey, the pixels
  // the item was featurised from), so a client can index and send them (WriteReplaySet).
  std::filesystem::path tiles_dir;
  std::string progress_name = "textile-eval";  // the progress line's program name
};

// textile::ParallelFor (indexer/core/parallel_for.h) with the progress line of every tool
// (done/total, rate, ETA, failures) at most once a second (none when `what` is empty); fn
// returns false for a failed item.
void ParallelFor(size_t n, int threads, const std::string& what,
                 const std::function<bool(size_t)>& fn);

// A job yields the items of one input (a Brodatz scan: its 16 tiles); it throws on bad input.
using Job = std::function<std::vector<Item>()>;
// Runs the jobs in parallel; keeps the items in job order and records failed jobs in `errors`.
std::vector<Item> RunJobs(const std::vector<Job>& jobs, int threads, const std::string& what,
                          std::vector<std::string>* errors);

// The item of one surface: features, and the per-table timings when `timed`.
Item MakeItem(std::string id, int label, const Surface& surface, const Featuriser& featuriser,
              bool timed);

// Rotated Brodatz (the data set's protocol, docs/evaluation.md): every D*/NAME.ANGLE.tiff cut into tiles of
// tile x tile; gallery = the 0 deg tiles, queries = every rotated tile, relevant = the texture's
// gallery tiles.
LabelledSet LoadBrodatz(const std::filesystem::path& root, const Featuriser& featuriser,
                        const LoadOptions& options);
// A folder of class folders of images (KTH-TIPS): all against all.
LabelledSet LoadClassFolders(const std::string& name, const std::filesystem::path& root,
                             const Featuriser& featuriser, const LoadOptions& options);
// A manifest with class labels (photometric directories are reconstructed): all against all.
// Named by its folder (DIR/manifest.jsonl) or else by the file's stem.
LabelledSet LoadCatalogue(const std::filesystem::path& manifest, const Featuriser& featuriser,
                          const LoadOptions& options);

// The set as files a client replays (textile-eval --write-sets; deploy/eval_query_check.sh):
// DIR/gallery.jsonl (index it with textile-index) and DIR/queries.jsonl (send it with
// textile-query --list; the same samples when the set is all against all, then with
// --exclude-self), {"id", "path", "class"} lines with the items' ids. Items whose file lies
// outside DIR are copied to DIR/CLASS/FILENAME (manifest paths must stay inside their folder).
// Throws on an item without a file (in-memory sets) or two items that would share a copy.
void WriteReplaySet(const LabelledSet& set, const std::filesystem::path& dir);

}  // namespace textile::eval
