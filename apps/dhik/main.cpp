// dhik: inverse kinematics from a Denavit-Hartenberg table. One file per subcommand; each is thin.
#include <fmt/format.h>

#include <iostream>

#include "common.hpp"

int main(int argc, char** argv) {
  using namespace dhik::cli;
  CLI::App app{"dhik: forward and inverse kinematics of serial robots from their D-H table"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "dhik 0.1.0");
  // Command-line errors read as the others do ("dhik: error: ..."), with CLI11's hint after.
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return fmt::format("dhik: error: {}\nRun with --help for more information.\n", e.what());
  });
  Outcome outcome;
  add_robots(app, outcome);
  add_show(app, outcome);
  add_fk(app, outcome);
  add_ik(app, outcome);
  add_paper(app, outcome);
  add_path(app, outcome);
  add_plot(app, outcome);
  add_view(app, outcome);
  add_import_urdf(app, outcome);
  // A misspelled command: CLI11 says only "A subcommand is required".
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
      known = known || sub->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "dhik: error: '" << argv[1] << "' is no command (the commands: " << names
                << ")\nRun with --help for more information.\n";
      return kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitBadInput;
  } catch (const dhik::Error& e) {
    std::cerr << "dhik: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "dhik: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  return outcome.exit_code;
}
