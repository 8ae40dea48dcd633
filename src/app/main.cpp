// SPDX-License-Identifier: GPL-3.0-or-later
// demcal: calibration and inverse-parameter optimisation for granular DEM. This file only wires
// the subcommands; each lives in its own file under src/app.
#include "version.hpp"
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <new>
#include <iostream>

#include "app/commands.hpp"
#include "calib/batch.hpp"
#include "contact/registry.hpp"
#include "core/dispatch.hpp"
#include "core/error.hpp"

namespace {

// SIGINT / SIGTERM: say where things stand and how to go on, then end as the signal would. Every
// output that --resume needs is already on disk at any instant (checkpoints and packings are
// renamed into place whole; the evaluation log's journal is appended record by record), so the
// handler only writes a message prepared in advance (write(2) is async-signal-safe).
char g_stop_message[2048];
std::size_t g_stop_length = 0;

void on_stop_signal(int sig) {
  const char* name = sig == SIGINT ? "demcal: interrupted (SIGINT)" : "demcal: stopped (SIGTERM)";
  if (::write(STDERR_FILENO, "\n", 1) < 0 || ::write(STDERR_FILENO, name, std::strlen(name)) < 0 ||
      ::write(STDERR_FILENO, g_stop_message, g_stop_length) < 0) {}
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void install_stop_handlers(int argc, char** argv) {
  std::string cmd;
  bool resume = false;
  for (int k = 0; k < argc; ++k) {
    cmd += (k ? " " : "") + std::string(argv[k]);
    resume = resume || std::string(argv[k]) == "--resume";
  }
  const std::string m =
      "; what had finished is on disk (the checkpoint, or every evaluation in the log).\n"
      "  continue with: " +
      cmd + (resume ? "" : " --resume") + "\n";
  g_stop_length = std::min(m.size(), sizeof g_stop_message);
  std::memcpy(g_stop_message, m.data(), g_stop_length);
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

int run_main(int argc, char** argv) {
  using namespace demcal;
  CLI::App app{"demcal " DEMCAL_VERSION
               " - DEM calibration for granular soils.\n"
               "Embedded DEM core: Hertz-Mindlin contacts with Coulomb friction and EPSD2 rolling resistance\n"
               "(LIGGGHTS-compatible), walls, quasi-2D slabs, HDF5/XDMF output, checkpoint and resume.\n"
               "Run `demcal run` for the embedded default job, `demcal <command> --help` for details."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(DEMCAL_VERSION) + " (kernels: " + kernel_isa() + ")");

  app::RunOptions ro;
  auto* run = app.add_subcommand("run",
                                 "Run a scene (the stages of a TOML config), a sinkhole case (a config with "
                                 "[sinkhole]), or the embedded default job");
  run->add_option("config", ro.config, "Scene or sinkhole-case TOML file (omit for the embedded default job)")
      ->check(CLI::ExistingFile);
  run->add_option("-o,--out", ro.out_dir, "Output directory (default: [output].directory of the config)");
  run->add_flag("--resume", ro.resume, "Continue from the checkpoint in the output directory");
  run->add_flag("--force", ro.force, "Replace an earlier run in the output directory (without it, one is refused)");
  run->add_option("-t,--threads", ro.threads, "OpenMP threads (default: config, else all cores)")
      ->check(CLI::NonNegativeNumber);
  run->add_flag("-q,--quiet", ro.quiet, "Print only the summary");
  run->add_flag("--packing-only", ro.packing_only,
                "Sinkhole cases: prepare (and fit) the packing, report its void ratio, stop");

  app::SinkholeReportOptions sro;
  auto* srep = app.add_subcommand(
      "sinkhole-report",
      "Compare sinkhole cases: z/D_t and strong contacts against T, and a table (from `demcal run <case>` outputs)");
  srep->add_option("dirs", sro.dirs, "Output directories of the cases")->required()->check(CLI::ExistingDirectory);
  srep->add_option("-o,--out", sro.out_dir, "Where the pictures and cases.md go");

  app::BenchOptions bo;
  auto* bench = app.add_subcommand(
      "bench", "Throughput on the standard scene: spheres of 1.8-3.0 mm settled in a box, then timed steps");
  bench->add_option("-n,--particles", bo.particles, "Number of spheres")->check(CLI::Range(10LL, 100000000LL));
  bench->add_option("-s,--steps", bo.steps, "Timed steps")->check(CLI::Range(1LL, 100000000LL));
  bench->add_option("-t,--threads", bo.threads, "OpenMP threads (default: all cores)")->check(CLI::NonNegativeNumber);
  bench->add_flag("--3d", bo.three_d, "A 3-D box instead of the quasi-2D slab 7.5 mm thick");
  bench->add_option("--cache", bo.cache_dir, "Where settled packings are kept for reuse");
  bench->add_option("--settle-time", bo.settle_time, "Simulated settling time before timing, s");
  bench
      ->add_option("--from", bo.from,
                   "Time the steps of this checkpoint instead (any World file, e.g. a sinkhole case's packing.h5)")
      ->check(CLI::ExistingFile);
  bench->add_flag("--open-holes", bo.open_holes,
                  "Open every wall's hole first (with --from: time a trapdoor's drainage)");
  bench->add_flag(
      "--fresh-contacts", bo.fresh_contacts,
      "Zero every contact's tangential spring and rolling torque first (as LIGGGHTS starts an exported state)");
  bench
      ->add_option(
          "--replicate", bo.replicate,
          "Copy the state N times along its periodic axis first (the scene `demcal export --replicate N` gives "
          "LIGGGHTS); contacts start afresh")
      ->check(CLI::Range(1, 64));

  app::ExportOptions eo;
  auto* exp = app.add_subcommand(
      "export", "Write a saved state as a LIGGGHTS 3.8 run (deck, data file, STL walls) to time or compare it there");
  exp->add_option("state", eo.state, "A World file: a checkpoint.h5 or a sinkhole case's packing.h5")
      ->required()
      ->check(CLI::ExistingFile);
  exp->add_option("--liggghts", eo.liggghts_dir, "Directory for in.demcal, data.demcal and wall_*.stl")->required();
  exp->add_flag("--open-holes", eo.open_holes, "Leave every wall's hole open (a trapdoor with its gate removed)");
  exp->add_option("--skin", eo.skin, "Neighbour skin for LIGGGHTS, m (default: the state's own)")
      ->check(CLI::NonNegativeNumber);
  exp->add_option("--steps", eo.steps, "Steps the deck runs")->check(CLI::Range(1LL, 1000000000LL));
  exp->add_option("--chunk", eo.chunk, "The deck runs in chunks of this many steps (one Loop time line each)")
      ->check(CLI::Range(1LL, 1000000000LL));
  exp->add_option(
         "--replicate", eo.replicate,
         "Copies of the particles along every periodic axis, the period as many times longer (LIGGGHTS 3.8's mesh "
         "walls abort in a periodic slab as thin as the sinkhole's; 2 copies run)")
      ->check(CLI::Range(1, 64));

  app::AorOptions ao;
  auto* aor = app.add_subcommand(
      "aor", "Angle of repose of the pile in a checkpoint (profile, cone and silhouette estimators)");
  aor->add_option("checkpoint", ao.checkpoint, "A run's checkpoint.h5")->required()->check(CLI::ExistingFile);
  aor->add_option("--axis", ao.axis, "A point on the pile axis, x y z (z = floor height), m")->expected(3);
  aor->add_option("--sectors", ao.sectors, "Azimuthal sectors of the profile estimator")->check(CLI::Range(1, 360));
  aor->add_option("--band", ao.band_lo, "Lower edge of the flank band, fraction of the pile height")
      ->check(CLI::Range(0.0, 1.0));
  aor->add_option("--photo", ao.photo,
                  "Also write a synthetic side photograph of the pile (PNG, 0.1 mm per pixel), and print its scale "
                  "and floor line for a [photo] table");
  aor->add_option("--photo-tilt", ao.photo_tilt, "Turn the synthetic camera by this many degrees");
  aor->add_option("--band-hi", ao.band_hi, "Upper edge of the flank band, fraction of the pile height")
      ->check(CLI::Range(0.0, 1.0));

  app::StudyOptions co, so;
  auto* cal = app.add_subcommand(
      "calibrate", "Fit friction parameters to a measured angle of repose (NLopt over lifting-cylinder tests)");
  cal->add_option("config", co.config,
                  "Study TOML file (see experiments/lifting_cylinder/*.toml); omit for the embedded default: fit "
                  "mu_r to 29 deg at mu_s = 0.4 on the reduced 30 mm test")
      ->check(CLI::ExistingFile);
  cal->add_option("-o,--out", co.out_dir, "Output directory (default: [output].directory of the config)");
  cal->add_flag("--resume", co.resume, "Continue from the evaluation logs in the output directory");
  cal->add_flag("-q,--quiet", co.quiet, "No progress lines within an evaluation");
  auto* sweep = app.add_subcommand("sweep", "Angle of repose over a list or grid of parameter values (CSV + PNG)");
  sweep->add_option("config", so.config, "Study TOML file with a [sweep] table")->required()->check(CLI::ExistingFile);
  sweep->add_option("-o,--out", so.out_dir, "Output directory (default: [output].directory of the config)");
  sweep->add_flag("--resume", so.resume, "Continue from sweep.log.h5 in the output directory");
  sweep->add_flag("--redraw", so.redraw,
                  "Write sweep.csv and the pictures again from the sweep.csv a finished run left there; runs nothing");
  sweep->add_flag("-q,--quiet", so.quiet, "No progress lines within an evaluation");
  app::StudyOptions seo;
  auto* sens = app.add_subcommand(
      "sensitivity", "Which parameters matter: Morris elementary effects and Sobol indices of the angle of repose");
  sens->add_option("config", seo.config, "Study TOML file with a [sensitivity] table (experiments/sensitivity/)")
      ->required()
      ->check(CLI::ExistingFile);
  sens->add_option("-o,--out", seo.out_dir, "Output directory (default: [output].directory of the config)");
  sens->add_flag("--resume", seo.resume, "Continue from sensitivity.log.h5 in the output directory");
  sens->add_flag("--redraw", seo.redraw,
                 "Write the tables and pictures again from the points.csv a finished run left there; runs nothing");

  app::ScalingOptions sco;
  auto* scal = app.add_subcommand(
      "scaling",
      "Particle scaling: one sinkhole case at several scaling factors S, fields at T_c compared (section 5.3)");
  scal->add_option("config", sco.config, "Scaling TOML file with a [scaling] table (experiments/scaling/)")
      ->required()
      ->check(CLI::ExistingFile);
  scal->add_option("-o,--out", sco.out_dir, "Output directory (default: [output].directory of the config)");
  scal->add_option("-t,--threads", sco.threads, "OpenMP threads per run (default: the case's, else all cores)")
      ->check(CLI::NonNegativeNumber);
  scal->add_flag("-q,--quiet", sco.quiet, "Only the summary of each run");

  app::PivOptions po;
  auto* pivc =
      app.add_subcommand("piv", "Image correlation (GeoPIV-RG style) of an image sequence: displacement and strain");
  pivc->add_option("config", po.config, "PIV TOML file (see src/io/piv_config.hpp, experiments/piv/)")
      ->required()
      ->check(CLI::ExistingFile);
  pivc->add_option("-o,--out", po.out_dir, "Output directory (default: [output].directory of the config)");

  auto* models = app.add_subcommand("models", "List the contact models a config may name");
  bool inputs_markdown = false;
  auto* inputs = app.add_subcommand("inputs", "Every experiment's inputs: unit, physical range, default, meaning");
  inputs->add_flag("--markdown", inputs_markdown, "As Markdown (docs/inputs.md)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message (or the help); a bad command line is bad input: status 2, not CLI11's
    // own codes (105 for a config file that does not exist, 109 for an unknown option, ...)
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (*run || *cal || *sweep || *sens || *scal) install_stop_handlers(argc, argv);
  try {
    const auto& group = calib::process_group();
    if (group.size > 1 && !*sweep && !*sens && !*cal)
      throw InputError(
          "under mpirun only `demcal sweep`, `demcal sensitivity` and `demcal calibrate` distribute their work over "
          "ranks; run this command as one process");
    if (*run) return app::run_command(ro);
    if (*srep) return app::sinkhole_report_command(sro);
    if (*bench) return app::bench_command(bo);
    if (*exp) return app::export_command(eo);
    if (*aor) return app::aor_command(ao);
    if (*cal) return app::calibrate_command(co);
    if (*sweep) return app::sweep_command(so);
    if (*sens) return app::sensitivity_command(seo);
    if (*scal) return app::scaling_command(sco);
    if (*pivc) return app::piv_command(po);
    if (*inputs) return app::inputs_command(inputs_markdown);
    if (*models) {
      for (const auto& m : contact_models()) std::printf("%-22s %s\n", m.name.c_str(), m.description.c_str());
      return 0;
    }
  } catch (const InputError& e) {
    std::fprintf(stderr, "demcal: input error: %s\n", e.what());
    calib::ProcessGroupScope::abort(2);  // the other ranks would wait for this one
    return 2;
  } catch (const SimulationError& e) {
    std::fprintf(stderr, "demcal: simulation stopped: %s\n", e.what());
    calib::ProcessGroupScope::abort(3);
    return 3;
  } catch (const OutputError& e) {
    std::fprintf(stderr, "demcal: output error: %s\n", e.what());
    calib::ProcessGroupScope::abort(3);
    return 3;
  } catch (const std::filesystem::filesystem_error& e) {
    // an output path that is a file, unwritable, too long, or a loop of links: the user's to fix
    std::fprintf(stderr, "demcal: input error: %s\n", e.what());
    calib::ProcessGroupScope::abort(2);
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "demcal: stopped: out of memory (a scene, sweep or image too large for this machine?)\n");
    calib::ProcessGroupScope::abort(3);
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "demcal: stopped: %s\n", e.what());
    calib::ProcessGroupScope::abort(3);
    return 3;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    demcal::calib::ProcessGroupScope mpi(argc, argv);
    return run_main(argc, argv);
  } catch (const demcal::InputError& e) {
    std::fprintf(stderr, "demcal: input error: %s\n", e.what());
    return 2;
  }
}
