// avatar-eval: the command-line front end. Parses arguments into the options
// struct of one library function, calls it, and maps errors to exit codes
// (pipeline/exit_codes.h). No logic lives here.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <string>

#include "assets/builtin.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "pipeline/avatar_info.h"
#include "pipeline/contact_sheet.h"
#include "pipeline/exit_codes.h"
#include "pipeline/render_job.h"

namespace {

constexpr const char* kVersion = "0.1.0";

std::string BuiltinList() {
  std::string s;
  for (const std::string& n : ae::BuiltinAvatarNames()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

void AddAvatarOption(CLI::App* app, std::string* avatar) {
  app->add_option("--avatar", *avatar,
                  "Built-in avatar name (" + BuiltinList() +
                      ") or path to a .gltf/.glb; default: the first built-in");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"avatar-eval: render-based scoring of facial-animation models"};
  app.set_version_flag("--version", kVersion);
  app.require_subcommand(1);

  // render
  ae::RenderJobOptions render;
  CLI::App* render_cmd =
      app.add_subcommand("render", "Render a coefficient sequence (or named coefficients)");
  AddAvatarOption(render_cmd, &render.avatar);
  render_cmd->add_option("--coeffs", render.coeffs, "(T, D) coefficient sequence, .npy");
  render_cmd->add_option("--frames", render.frames, "Half-open frame range A:B (default: all)");
  render_cmd->add_option("--set", render.sets,
                         "NAME=VALUE coefficient setting (repeatable); without --coeffs renders "
                         "one frame from these alone");
  render_cmd->add_option("--spp", render.render.spp, "Samples per pixel: 1, 4 or 16")
      ->capture_default_str();
  render_cmd->add_option("--threads", render.render.threads, "Threads (0 = all cores)")
      ->capture_default_str();
  render_cmd->add_option("--width", render.render.width, "Image width, px")->capture_default_str();
  render_cmd->add_option("--height", render.render.height, "Image height, px")
      ->capture_default_str();
  render_cmd->add_flag("--shadows", render.render.shadows, "Trace shadow rays");
  render_cmd->add_option("--format", render.format, "png (8-bit sRGB) or exr (linear + AOVs)")
      ->capture_default_str();
  render_cmd->add_option("--out", render.out_dir, "Output folder")->required();

  // info
  std::string info_avatar;
  CLI::App* info_cmd = app.add_subcommand("info", "Describe an avatar");
  AddAvatarOption(info_cmd, &info_avatar);

  // contact-sheet
  ae::ContactSheetOptions sheet;
  CLI::App* sheet_cmd = app.add_subcommand(
      "contact-sheet", "One PNG: avatars (rows) x expressions (columns), rendered");
  sheet_cmd->add_option("--avatar", sheet.avatars,
                        "Avatar names or paths (repeatable; default: every built-in)");
  sheet_cmd->add_option("--downscale", sheet.downscale, "Cell = 960x640 render / this factor")
      ->capture_default_str();
  sheet_cmd->add_option("--spp", sheet.spp, "Samples per pixel: 1, 4 or 16")->capture_default_str();
  sheet_cmd->add_option("--threads", sheet.threads, "Threads (0 = all cores)")
      ->capture_default_str();
  sheet_cmd->add_option("--out", sheet.out, "Output .png")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "avatar-eval: usage error: %s (see avatar-eval --help)\n", what.c_str());
    return ae::kExitUsage;
  }

  try {
    if (*render_cmd) {
      const ae::RenderJobResult r = ae::RunRenderJob(render);
      std::fprintf(stderr, "rendered %ld frames to %s in %.2f s (%.1f frames/s)\n", r.frames,
                   render.out_dir.c_str(), r.seconds, r.frames / r.seconds);
    } else if (*sheet_cmd) {
      const auto [w, h] = ae::WriteContactSheet(sheet);
      std::fprintf(stderr, "wrote %s (%dx%d)\n", sheet.out.c_str(), w, h);
    } else if (*info_cmd) {
      std::cout << ae::DescribeAvatar(ae::LoadAvatar(ae::ResolveAvatar(info_avatar)));
    }
  } catch (const ae::Error& e) {
    std::fprintf(stderr, "avatar-eval: error: %s\n", e.what());
    return ae::ExitCodeFor(e.kind());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "avatar-eval: internal error: %s\n", e.what());
    return ae::kExitInternal;
  }
  return ae::kExitOk;
}
