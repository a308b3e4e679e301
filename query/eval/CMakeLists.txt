# textile::eval: the evaluation behind textile-eval and textile-fusion-study (docs/evaluation.md):
# labelled sets featurised by the indexer's code, retrieval metrics, rankings, the thesis
# experiment, stability sweeps, speed against accuracy and the report.
textile_add_library(NAME eval
  SRCS retrieval_metrics.cc labelled_set.cc fusion_learning.cc distance_matrices.cc curve_analysis.cc synthetic_capture.cc
       photometric_sweeps.cc retrieval_study.cc report_charts.cc ranking_check.cc
  DEPS textile::ranking textile::features textile::store textile::photometric textile::synth textile::io
       textile::core nlohmann_json::nlohmann_json opencv_imgcodecs)
