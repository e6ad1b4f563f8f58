// tactile: one executable, git-style subcommands (see `tactile --help`).
#include "app/cli.h"
#include "engine/core/error.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>

int main(int argc, char** argv) {
  using namespace tactile::cli;
  auto& cmds = registry();
  std::sort(cmds.begin(), cmds.end(), [](auto& a, auto& b) { return a.name < b.name; });
  auto usage = [&](FILE* to) {
    std::fprintf(to, "usage: tactile COMMAND [options]   (tactile COMMAND --help for each)\n\n"
                     "Contact-aware retargeting of skinned character motion.\n\ncommands:\n");
    for (const auto& c : cmds)
      std::fprintf(to, "  %-16s %s\n", c.name.c_str(), c.summary.c_str());
  };
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help")) {
    usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::printf("tactile 0.1.0\n");
    return 0;
  }
  auto it = std::find_if(cmds.begin(), cmds.end(), [&](auto& c) { return c.name == argv[1]; });
  if (it == cmds.end()) {
    std::fprintf(stderr, "tactile: unknown command '%s'\n\n", argv[1]);
    usage(stderr);
    return 2;
  }
  try {
    const int rc = it->run(argc - 1, argv + 1);
    // What a command prints (tables, JSON) is its output too: a failed write (a full disk, a
    // closed pipe) is an error, not a silent exit 0.
    if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
      std::fprintf(stderr, "tactile %s: error: writing to standard output failed: %s\n",
                   it->name.c_str(), std::strerror(errno));
      return 1;
    }
    return rc;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "tactile %s: %s (see tactile %s --help)\n", it->name.c_str(), e.what(),
                 it->name.c_str());
    return 2;
  } catch (const tactile::Cancelled&) {
    std::fprintf(stderr, "\ntactile %s: cancelled\n", it->name.c_str());
    return 130;
  } catch (const tactile::Error& e) {
    std::fprintf(stderr, "tactile %s: error: %s\n", it->name.c_str(), e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tactile %s: internal error: %s\n", it->name.c_str(), e.what());
    return 1;
  }
}
