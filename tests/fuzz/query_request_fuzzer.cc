// The query service's request validation and decoding: query::AnswerSearch and AnswerGetSample,
// the bodies of the gRPC Search and GetSample handlers, on a textile.v1.SearchRequest as it
// arrives on the wire. The catalogue is real: a RocksDB store of procedural textures' features
// (every method and data type) written in a temp dir at the first input and served by a
// LocalEngine, as textile-query-server serves a store; uploaded images and captures go through
// the server's QueryFeaturizer (the indexer's decoding, reconstruction and features). The same
// bytes read as a GetSampleRequest (field 1, the SearchRequest's sample_id, is its id) drive
// GetSample.
// Findings: a crash, an allocation beyond the fuzzer's limit, a status outside the documented
// refusals (INTERNAL is an exception nobody expected), an answer that breaks the contract (more
// than k matches, out of order, outside the filter), or an EXACT answer that differs from
// BRUTE_FORCE's (docs/query.md: exact means what a brute-force scan returns).
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include <unistd.h>

#include "query/service/local_engine.h"
#include "query/service/query_service.h"
#include "tests/fuzz/fuzz_input.h"
#include "tests/testing/feature_catalogue.h"

namespace {
namespace fs = std::filesystem;
using textile::query::RequestLimits;

// The store, its secondary directory and the scratch directory, removed at exit.
struct Catalogue {
  fs::path root;
  std::unique_ptr<textile::query::LocalEngine> engine;
  std::unique_ptr<textile::query::QueryFeaturizer> featurizer;

  Catalogue() {
    root = (fs::exists("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path()) /
           ("textile_fuzz_query_" + std::to_string(getpid()));
    fs::remove_all(root);
    {
      auto store = textile::store::FeatureStore::Open(root / "store");
      // 3 textures x 2 rotations: classes c000..c002, ids t000_r0 ... t002_r1.
      textile::testing::CommitSamples(
          *store, textile::testing::ProceduralFeatureCatalogue(3, {0, 40}, 48, 5));
      store->Flush();
    }
    textile::query::ServingOptions serving;
    serving.db = root / "store";
    serving.secondary_dir = root / "secondary";
    engine = std::make_unique<textile::query::LocalEngine>(serving, 0);
    fs::create_directories(root / "scratch");
    featurizer = std::make_unique<textile::query::QueryFeaturizer>(
        root / "scratch", textile::photometric::ReconstructOptions());
  }
  ~Catalogue() {
    engine.reset();
    std::error_code ec;
    fs::remove_all(root, ec);
  }
};

Catalogue& TheCatalogue() {
  static Catalogue catalogue;
  return catalogue;
}

// A small limit, so the fuzzer reaches it with small inputs.
RequestLimits Limits() {
  RequestLimits limits;
  limits.max_k = 1000;
  limits.max_name = 256;
  limits.max_upload_pixels = 256 * 256;
  return limits;
}

grpc::Status Answer(const textile::v1::SearchRequest& request, textile::v1::SearchResponse* response) {
  Catalogue& c = TheCatalogue();
  grpc::Status status(grpc::StatusCode::UNKNOWN, "finish was not called");
  int calls = 0;
  textile::query::AnswerSearch(*c.engine, *c.featurizer, Limits(), request,
                               std::make_shared<textile::query::StopToken>(), response,
                               [&](const grpc::Status& s) {
                                 status = s;
                                 ++calls;
                               });
  if (calls != 1) __builtin_trap();  // the call would hang or finish twice
  return status;
}

bool Refusal(grpc::StatusCode code) {
  return code == grpc::StatusCode::INVALID_ARGUMENT || code == grpc::StatusCode::NOT_FOUND ||
         code == grpc::StatusCode::RESOURCE_EXHAUSTED;
}

void CheckAnswer(const textile::v1::SearchRequest& request,
                 const textile::v1::SearchResponse& response) {
  const int k = request.k() == 0 ? 10 : request.k();
  if (response.matches_size() > k) __builtin_trap();
  for (int i = 0; i < response.matches_size(); ++i) {
    const textile::v1::Match& m = response.matches(i);
    if (std::isnan(m.distance())) __builtin_trap();
    if (!request.filter().class_name().empty() && m.class_name() != request.filter().class_name())
      __builtin_trap();
    if (m.id().rfind(request.filter().id_prefix(), 0) != 0) __builtin_trap();
    if (request.exclude_self() && m.id() == response.query_id()) __builtin_trap();
    if (i > 0) {
      const textile::v1::Match& p = response.matches(i - 1);
      if (p.distance() > m.distance() || (p.distance() == m.distance() && p.id() >= m.id()))
        __builtin_trap();
    }
  }
}

}  // namespace

// The catalogue is made before the first input (libFuzzer's -timeout is per input; under ASan on
// a busy machine the store and its load take longer than one). The corpus replay test makes it
// at its first input.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  TheCatalogue();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  textile::v1::SearchRequest request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;  // gRPC refuses it first
  textile::v1::SearchResponse response;
  const grpc::Status status = Answer(request, &response);
  if (status.ok()) {
    CheckAnswer(request, response);
    // Exact is brute force's answer, bit for bit. Stored ids and raw vectors only: an upload
    // would be featurised again for the same vectors.
    if (request.mode() == textile::v1::EXACT &&
        (request.has_vectors() || request.query_case() == textile::v1::SearchRequest::kSampleId)) {
      textile::v1::SearchRequest brute = request;
      brute.set_mode(textile::v1::BRUTE_FORCE);
      textile::v1::SearchResponse reference;
      if (!Answer(brute, &reference).ok()) __builtin_trap();
      if (reference.matches_size() != response.matches_size()) __builtin_trap();
      for (int i = 0; i < response.matches_size(); ++i)
        if (reference.matches(i).id() != response.matches(i).id() ||
            reference.matches(i).distance() != response.matches(i).distance())
          __builtin_trap();
    }
  } else if (!Refusal(status.error_code()) || status.error_message().empty()) {
    __builtin_trap();
  }

  textile::v1::GetSampleRequest get;
  if (get.ParseFromArray(data, static_cast<int>(size))) {
    textile::v1::Sample sample;
    const grpc::Status got =
        textile::query::AnswerGetSample(*TheCatalogue().engine, Limits(), get, &sample);
    if (got.ok() ? sample.id() != get.id() || sample.tables_size() == 0
                 : got.error_code() != grpc::StatusCode::INVALID_ARGUMENT &&
                       got.error_code() != grpc::StatusCode::NOT_FOUND)
      __builtin_trap();
  }
  return 0;
}
