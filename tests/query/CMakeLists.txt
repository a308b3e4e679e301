# Each file is one gtest executable; cases are discovered as ctest tests labelled "query".
foreach(name retrieval_metrics distance_transform fusion_defaults)
  textile_add_test(NAME query_${name}_test SRCS ${name}_test.cc DEPS textile::query_eval)
endforeach()
# The tool test runs textile-synth and textile-fusion-study.
textile_add_test(NAME query_fusion_study_tool_test SRCS fusion_study_tool_test.cc
  DEPS textile::query_eval textile::features textile::photometric textile::io textile::testing
       nlohmann_json::nlohmann_json)
add_dependencies(query_fusion_study_tool_test textile-fusion-study textile-synth)
# Real data (../shared/data): the default fusion's figures against issue 8's goals.
textile_add_test(NAME query_accuracy_test SRCS accuracy_test.cc
  DEPS textile::testing nlohmann_json::nlohmann_json)
add_dependencies(query_accuracy_test textile-fusion-study)

# Query service tests (`ctest -L query`): exactness against brute force, the loader and its
# catch-up, the gRPC server started for real on port 0, MPI shards with real mpirun.

foreach(name searcher projection cluster_index catalogue_loader feature_record server mpi client server_security)
  textile_add_test(NAME query_${name}_test SRCS ${name}_test.cc
    DEPS textile::query textile::testing_query textile::testing_grpc)
endforeach()
target_compile_definitions(query_mpi_test PRIVATE ${TEXTILE_MPIEXEC_DEF})
add_dependencies(query_server_test textile-query-server)
add_dependencies(query_server_security_test textile-query-server textile-query)
add_dependencies(query_mpi_test textile-query-server)
add_dependencies(query_client_test textile-query-server textile-query textile-query-load
  textile-index)
if(TARGET textile_query_python)
  add_dependencies(query_client_test textile_query_python)
endif()
# textile::eval (query/eval/) and textile-eval.
textile_add_test(NAME query_eval_curve_analysis_test SRCS eval/curve_analysis_test.cc DEPS textile::eval)
textile_add_test(NAME query_eval_report_charts_test SRCS eval/report_charts_test.cc
  DEPS textile::eval textile::testing)
textile_add_test(NAME query_eval_tool_test SRCS eval_tool_test.cc
  DEPS textile::testing nlohmann_json::nlohmann_json)
add_dependencies(query_eval_tool_test textile-eval textile-fusion-study textile-synth)
# deploy/eval_query_check.sh on tiny sets: the report's figures through the real service.
textile_add_test(NAME query_eval_query_check_test SRCS eval_query_check_test.cc
  DEPS textile::testing nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc)
add_dependencies(query_eval_query_check_test textile-eval textile-eval-check textile-index
  textile-query-server textile-query)
# textile-web (query/web/) end to end.
add_subdirectory(web)
