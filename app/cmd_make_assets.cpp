// tactile make-assets --out DIR: writes the bundled default assets (engine/generator/bundle.h),
// bit for bit the files committed in assets/.
#include "app/cli.h"
#include "engine/core/error.h"
#include "engine/generator/bundle.h"

#include <cstdio>
#include <filesystem>

namespace tactile::cli {
namespace {

int run(int argc, char** argv) {
  std::string out;
  std::vector<std::string> only;
  bool quiet = false, list = false;
  ArgParser p("make-assets", "--out DIR [--only UNIT,...] [--list]",
              "Writes the bundled defaults under DIR: characters/{average,slim,bulky,child}.glb\n"
              "(T-pose, skinned), motions/<motion>.{glb,bvh,contacts.json} for every motion of\n"
              "make-motion authored on average, references/<target>/<motion>.bvh (the contact\n"
              "motions authored on slim, bulky and child: ground truth of the evaluation) and\n"
              "README.md. Deterministic: the same build\n"
              "writes the same bytes (the repository's assets/ are made this way:\n"
              "./tactile.sh assets). Units (for --only): characters/<preset>, motions/<motion>,\n"
              "references/<target>/<motion>, README.");
  p.option("--out", "DIR", "output folder (created when missing)", &out)
      .multi("--only", "UNIT", "write only these units (repeatable or comma-separated)", &only,
             true)
      .flag("--list", "print the units and their files, write nothing", &list)
      .flag("--quiet", "no progress bar", &quiet);
  if (!p.parse(argc, argv)) return 0;
  if (list) {
    for (const auto& u : gen::bundle_units()) {
      std::printf("%s:", u.c_str());
      for (const auto& f : gen::bundle_unit_files(u))
        std::printf(" %s", f.c_str());
      std::printf("\n");
    }
    return 0;
  }
  if (out.empty()) throw UsageError("--out is required");
  try {
    for (const auto& u : only)
      gen::bundle_unit_files(u); // throws listing the units
  } catch (const Error& e) {
    throw UsageError(e.what());
  }
  ProgressBar bar("make-assets", quiet);
  gen::write_bundle(out, only, bar.callback());
  bar.finish();
  namespace fs = std::filesystem;
  std::uintmax_t total = 0;
  int files = 0;
  for (const auto& u : only.empty() ? gen::bundle_units() : only)
    for (const auto& f : gen::bundle_unit_files(u)) {
      total += fs::file_size(fs::path(out) / f);
      ++files;
    }
  std::printf("wrote %d files under %s (%.2f MB)\n", files, out.c_str(), double(total) / 1e6);
  return 0;
}

} // namespace
} // namespace tactile::cli

TACTILE_COMMAND("make-assets", "write the bundled default characters and motions (assets/)",
                tactile::cli::run);
