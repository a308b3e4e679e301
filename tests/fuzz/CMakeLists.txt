# libFuzzer targets (deploy/fuzz.sh builds them with clang and runs them) and, in the normal
# suite, one replay of each target's corpus (tests/fuzz/corpus/TARGET/) through the same code.
textile_add_fuzzer(NAME light_triples SRCS light_triples_fuzzer.cc DEPS textile::io)
textile_add_fuzzer(NAME catalogue SRCS catalogue_fuzzer.cc DEPS textile::io)
textile_add_fuzzer(NAME npy SRCS npy_fuzzer.cc DEPS textile::io)
textile_add_fuzzer(NAME sample_image SRCS sample_image_fuzzer.cc DEPS textile::io)
textile_add_fuzzer(NAME map SRCS map_fuzzer.cc DEPS textile::store)
textile_add_fuzzer(NAME sample_meta SRCS sample_meta_fuzzer.cc DEPS textile::store)
textile_add_fuzzer(NAME feature_vector SRCS feature_vector_fuzzer.cc
  DEPS textile::features textile::proto nlohmann_json::nlohmann_json)
textile_add_fuzzer(NAME job_record SRCS job_record_fuzzer.cc DEPS textile::store)
textile_add_fuzzer(NAME error_record SRCS error_record_fuzzer.cc DEPS textile::store)
textile_add_fuzzer(NAME render_request SRCS render_request_fuzzer.cc DEPS textile::render)
textile_add_fuzzer(NAME query_request SRCS query_request_fuzzer.cc
  DEPS textile::query_service textile::testing_query)
