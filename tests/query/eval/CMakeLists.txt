# textile::eval (query/eval/): retrieval metrics, curves, the report's charts.
textile_add_test(NAME eval_retrieval_metrics_test SRCS retrieval_metrics_test.cc DEPS textile::eval)
textile_add_test(NAME eval_curve_analysis_test SRCS curve_analysis_test.cc DEPS textile::eval)
textile_add_test(NAME eval_report_charts_test SRCS report_charts_test.cc
  DEPS textile::eval textile::testing)
textile_add_test(NAME eval_fusion_learning_test SRCS fusion_learning_test.cc
  DEPS textile::eval textile::search textile::testing_query)
