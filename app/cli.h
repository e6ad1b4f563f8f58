// The tactile command line: a registry of git-style subcommands, a small flag parser that
// writes --help from the declared flags, and a progress bar on stderr.
// Each app/cmd_*.cpp registers itself with TACTILE_COMMAND and needs no edit elsewhere.
#pragma once

#include "engine/core/progress.h"

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace tactile::cli {

/// A wrong command line: printed with the subcommand's usage, exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Command {
  std::string name;
  std::string summary;
  std::function<int(int argc, char** argv)> run; ///< argv[0] is the subcommand name
};

std::vector<Command>& registry();
struct Registrar {
  Registrar(std::string name, std::string summary, std::function<int(int, char**)> run);
};
#define TACTILE_CAT2(a, b) a##b
#define TACTILE_CAT(a, b) TACTILE_CAT2(a, b)
#define TACTILE_COMMAND(name, summary, fn)                                                         \
  static ::tactile::cli::Registrar TACTILE_CAT(tactile_registrar_, __LINE__)(name, summary, fn)

/// Declarative flags. parse() returns false when --help was printed (exit 0 then).
class ArgParser {
public:
  ArgParser(std::string command, std::string synopsis, std::string description = {});
  ArgParser& flag(const std::string& name, const std::string& help, bool* out);
  ArgParser& option(const std::string& name, const std::string& metavar, const std::string& help,
                    std::string* out);
  ArgParser& option(const std::string& name, const std::string& metavar, const std::string& help,
                    double* out);
  ArgParser& option(const std::string& name, const std::string& metavar, const std::string& help,
                    int* out);
  /// Repeatable option; values may also be given comma-separated when split_commas.
  ArgParser& multi(const std::string& name, const std::string& metavar, const std::string& help,
                   std::vector<std::string>* out, bool split_commas = false);
  ArgParser& positional(const std::string& name, const std::string& help, std::string* out,
                        bool required = true);
  bool parse(int argc, char** argv);
  std::string help() const;
  /// True when the named option was given on the command line.
  bool given(const std::string& name) const;

private:
  struct Opt {
    std::string name, metavar, help;
    std::function<void(const std::string&)> set;
    bool is_flag = false;
    bool seen = false;
  };
  struct Pos {
    std::string name, help;
    std::string* out;
    bool required;
  };
  std::string command_, synopsis_, description_;
  std::vector<Opt> opts_;
  std::vector<Pos> pos_;
};

/// Prints each warning on stderr as "warning: TEXT".
void print_warnings(const std::vector<std::string>& warnings);

/// A progress bar on stderr: redraws in place on a terminal, prints every 10% otherwise.
class ProgressBar {
public:
  explicit ProgressBar(std::string label, bool quiet = false);
  ~ProgressBar();
  bool update(double fraction, const std::string& stage);
  ProgressFn callback();
  void finish();

private:
  std::string label_;
  bool quiet_, tty_, done_ = false;
  int last_tenth_ = -1;
  double start_;
  std::string last_line_;
};

} // namespace tactile::cli
