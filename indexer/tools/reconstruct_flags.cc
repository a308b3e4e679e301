#include "indexer/tools/reconstruct_flags.h"

#include <string>

namespace textile::tools {

void AddReconstructFlags(CLI::App& app, photometric::ReconstructOptions* options) {
  using photometric::kIntegratorNames;
  using photometric::kPsMethodNames;
  options->ps.method = kDefaultPsMethod;
  options->integrator = photometric::Integrator::kFrankotChellappa;
  auto set_method = [options](const std::string& name) {
    options->ps.method = kPsMethodNames.Parse(name);
  };
  app.add_option_function<std::string>("--ps-method", set_method,
                                       "photometric stereo: ls (Woodham least squares) or robust "
                                       "(rejects shadowed/specular observations, N >= 4)")
      ->check(CLI::IsMember(kPsMethodNames.Names()))
      ->default_str(std::string(kPsMethodNames.Name(options->ps.method)));
  app.add_option_function<std::string>("--method", set_method, "")
      ->check(CLI::IsMember(kPsMethodNames.Names()))
      ->group("");  // hidden: the old spelling of --ps-method
  app.add_option_function<std::string>(
         "--integrator",
         [options](const std::string& name) { options->integrator = kIntegratorNames.Parse(name); },
         "height integration: fc (Frankot-Chellappa, periodic) or dct (Poisson, Neumann boundary)")
      ->check(CLI::IsMember(kIntegratorNames.Names()))
      ->default_str(std::string(kIntegratorNames.Name(options->integrator)));
  app.add_option("--max-condition", options->ps.max_condition_number,
                 "refuse light sets whose condition number exceeds this")
      ->capture_default_str();
  app.add_flag("--estimate-intensities", options->estimate_intensities,
               "estimate the per-light intensities from the sample (semi-calibrated photometric "
               "stereo) instead of trusting light_intensities.txt");
}

}  // namespace textile::tools
