# deploy/bench.sh --tiny end to end (every benchmark at its smallest size, the data each needs)
# and deploy/bench_tables.py on a copy of docs/benchmarks.md.
textile_add_test(NAME deploy_bench_test SRCS bench_test.cc
  DEPS textile::testing nlohmann_json::nlohmann_json)
add_dependencies(deploy_bench_test textile-synth textile-features textile-index textile-query-bench
  textile-render-bench features_benchmark)
