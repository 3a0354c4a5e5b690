// facecap evaluate RESULT_DIR TRUTH_DIR: accuracy tables of a result against a simulated take's
// truth (issue 9 item 5), printed and written as RESULT_DIR/evaluation.json.

#include <filesystem>
#include <iostream>

#include "facecap/app/commands.h"
#include "facecap/pipeline/evaluation.h"
#include "facecap/util/atomic_file.h"

namespace facecap::app {

void AddEvaluateCommand(CLI::App& app) {
  CLI::App* evaluate =
      app.add_subcommand("evaluate", "Accuracy of a result folder against a take's truth/ folder.");
  struct Arguments {
    std::string result;
    std::string truth;
    std::string layout;
    std::string json;
    double tolerance_mm = 1.5;
  };
  auto args = std::make_shared<Arguments>();
  evaluate->add_option("RESULT_DIR", args->result, "result folder of facecap track or solve")
      ->required();
  evaluate->add_option("TRUTH_DIR", args->truth, "the take's truth/ folder")->required();
  evaluate->add_option("--layout", args->layout,
                       "layout.yaml for the marker groups (default: the result's, else the "
                       "take's beside TRUTH_DIR)");
  evaluate->add_option("--json", args->json,
                       "where to write the JSON (default "
                       "RESULT_DIR/evaluation.json)");
  evaluate
      ->add_option("--label-tolerance-mm", args->tolerance_mm,
                   "a label is right within this distance of its truth marker")
      ->capture_default_str();
  evaluate->callback([args] {
    namespace fs = std::filesystem;
    fs::path layout = args->layout;
    if (layout.empty()) {
      layout = fs::path(args->result) / "layout.yaml";
      if (!fs::is_regular_file(layout))
        layout = fs::path(args->truth).parent_path() / "layout.yaml";
    }
    EvaluationOptions options;
    options.label_tolerance_mm = args->tolerance_mm;
    const nlohmann::ordered_json evaluation =
        EvaluateResult(args->result, args->truth, layout, options);
    PrintEvaluation(evaluation, std::cout);
    const fs::path json =
        args->json.empty() ? fs::path(args->result) / "evaluation.json" : fs::path(args->json);
    WriteFileAtomically(json, [&](std::ostream& out) { out << evaluation.dump(2) << "\n"; });
    std::cout << "wrote " << json.string() << "\n";
  });
}

}  // namespace facecap::app
