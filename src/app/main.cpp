// SPDX-License-Identifier: GPL-3.0-or-later
// demcal: calibration and inverse-parameter optimisation for granular DEM. This file only parses
// the command line and prints: each subcommand is a method of the study runner
// (engine/runner.hpp), whose lines it prints through the terminal's report sink.
#include "version.hpp"
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <new>
#include <iostream>

#include "bench/bench_command.hpp"
#include "engine/report.hpp"
#include "engine/campaign.hpp"
#include "engine/runner.hpp"
#include "calib/batch.hpp"
#include "contact/registry.hpp"
#include "core/dispatch.hpp"
#include "core/error.hpp"
#include "sim/simulation.hpp"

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

using namespace demcal;

// Every subcommand's options, and which subcommand the command line named.
struct Commands {
  engine::RunOptions run;
  engine::SinkholeReportOptions sinkhole_report;
  bench::BenchOptions bench;
  engine::ExportOptions export_;
  engine::AorOptions aor;
  engine::StudyOptions calibrate, sweep, sensitivity;
  engine::ScalingOptions scaling;
  engine::PivOptions piv;
  engine::CampaignOptions campaign;
  std::string campaign_shard;
  bool campaign_resume = false;
  bool inputs_markdown = false;
  CLI::App *run_cmd = nullptr, *sinkhole_report_cmd = nullptr, *bench_cmd = nullptr, *export_cmd = nullptr,
           *aor_cmd = nullptr, *calibrate_cmd = nullptr, *sweep_cmd = nullptr, *sensitivity_cmd = nullptr,
           *scaling_cmd = nullptr, *piv_cmd = nullptr, *models_cmd = nullptr, *inputs_cmd = nullptr,
           *campaign_cmd = nullptr;
};

// The subcommands of the scene and sinkhole runs, and their report.
void add_run_commands(CLI::App& app, Commands& c) {
  c.run_cmd = app.add_subcommand("run",
                                 "Run a scene (the stages of a TOML config), a sinkhole case (a config with "
                                 "[sinkhole]), or the embedded default job");
  c.run_cmd->add_option("config", c.run.config, "Scene or sinkhole-case TOML file (omit for the embedded default job)")
      ->check(CLI::ExistingFile);
  c.run_cmd->add_option("-o,--out", c.run.out_dir, "Output directory (default: [output].directory of the config)");
  c.run_cmd->add_flag("--resume", c.run.resume, "Continue from the checkpoint in the output directory");
  c.run_cmd->add_flag("--force", c.run.force,
                      "Replace an earlier run in the output directory (without it, one is refused)");
  c.run_cmd->add_option("-t,--threads", c.run.threads, "OpenMP threads (default: config, else all cores)")
      ->check(CLI::NonNegativeNumber);
  c.run_cmd->add_flag("-q,--quiet", c.run.quiet, "Print only the summary");
  c.run_cmd->add_flag("--large", c.run.large,
                      "Run a scene whose stages may take more than 1e12 particle-steps (refused without it)");
  c.run_cmd->add_flag("--packing-only", c.run.packing_only,
                      "Sinkhole cases: prepare (and fit) the packing, report its void ratio, stop");

  c.sinkhole_report_cmd = app.add_subcommand(
      "sinkhole-report",
      "Compare sinkhole cases: z/D_t and strong contacts against T, and a table (from `demcal run <case>` outputs)");
  c.sinkhole_report_cmd->add_option("dirs", c.sinkhole_report.dirs, "Output directories of the cases")
      ->required()
      ->check(CLI::ExistingDirectory);
  c.sinkhole_report_cmd->add_option("-o,--out", c.sinkhole_report.out_dir, "Where the pictures and cases.md go");
}

// A -t above the machine's cores runs on the cores (sim/simulation.hpp, bounded_thread_count): said
// once, before the run.
void note_threads(int requested) {
  const int used = demcal::bounded_thread_count(requested);
  if (requested > used)
    std::fprintf(stderr, "demcal: note: -t %d exceeds this machine's %d cores; running %d threads\n", requested, used,
                 used);
}

// bench's and export's --lift: the same motion started in both (the lifting cylinder's lift).
void add_lift_options(CLI::App* cmd, std::string& wall, double& speed) {
  cmd->add_option("--lift", wall,
                  "Move this wall along its axis (a cylinder's; a plate's normal) from the state's time on, as the "
                  "lifting-cylinder test lifts its cylinder (--lift cylinder on a saved lifting-cylinder packing)");
  cmd->add_option("--lift-speed", speed, "The --lift wall's speed, m/s (default 0.008, the test's)")
      ->check(CLI::Range(1e-6, 10.0));
}

// The subcommands of benchmark, LIGGGHTS export, the angle of a saved pile.
void add_tool_commands(CLI::App& app, Commands& c) {
  c.bench_cmd = app.add_subcommand(
      "bench", "Throughput on the standard scene: spheres of 1.8-3.0 mm settled in a box, then timed steps");
  c.bench_cmd->add_option("-n,--particles", c.bench.particles, "Number of spheres")
      ->check(CLI::Range(10LL, 100000000LL));
  c.bench_cmd->add_option("-s,--steps", c.bench.steps, "Timed steps")->check(CLI::Range(1LL, 100000000LL));
  c.bench_cmd->add_option("-t,--threads", c.bench.threads, "OpenMP threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  c.bench_cmd->add_flag("--3d", c.bench.three_d, "A 3-D box instead of the quasi-2D slab 7.5 mm thick");
  c.bench_cmd->add_option("--cache", c.bench.cache_dir, "Where settled packings are kept for reuse");
  c.bench_cmd->add_option("--settle-time", c.bench.settle_time, "Simulated settling time before timing, s");
  c.bench_cmd
      ->add_option("--from", c.bench.from,
                   "Time the steps of this checkpoint instead (any World file, e.g. a sinkhole case's packing.h5)")
      ->check(CLI::ExistingFile);
  c.bench_cmd->add_flag("--open-holes", c.bench.open_holes,
                        "Open every wall's hole first (with --from: time a trapdoor's drainage)");
  c.bench_cmd->add_flag(
      "--fresh-contacts", c.bench.fresh_contacts,
      "Zero every contact's tangential spring and rolling torque first (as LIGGGHTS starts an exported state)");
  c.bench_cmd
      ->add_option(
          "--replicate", c.bench.replicate,
          "Copy the state N times along its periodic axis first (the scene `demcal export --replicate N` gives "
          "LIGGGHTS); contacts start afresh")
      ->check(CLI::Range(1, 64));
  c.bench_cmd
      ->add_option("--skin", c.bench.skin,
                   "Neighbour skin, m, instead of the state's own (e.g. the one `demcal export --skin` gives LIGGGHTS)")
      ->check(CLI::Validator(
          [](std::string& v) {
            char* end = nullptr;
            const double s = std::strtod(v.c_str(), &end);
            return (end != v.c_str() && *end == '\0' && s > 0.0 && std::isfinite(s))
                       ? std::string()
                       : "the skin must be a length in metres > 0, not '" + v + "'";
          },
          "SKIN > 0"));
  add_lift_options(c.bench_cmd, c.bench.lift_wall, c.bench.lift_speed);

  c.export_cmd = app.add_subcommand(
      "export", "Write a saved state as a LIGGGHTS 3.8 run (deck, data file, STL walls) to time or compare it there");
  c.export_cmd->add_option("state", c.export_.state, "A World file: a checkpoint.h5 or a sinkhole case's packing.h5")
      ->required()
      ->check(CLI::ExistingFile);
  c.export_cmd->add_option("--liggghts", c.export_.liggghts_dir, "Directory for in.demcal, data.demcal and wall_*.stl")
      ->required();
  c.export_cmd->add_flag("--open-holes", c.export_.open_holes,
                         "Leave every wall's hole open (a trapdoor with its gate removed)");
  c.export_cmd->add_option("--skin", c.export_.skin, "Neighbour skin for LIGGGHTS, m (default: the state's own)")
      ->check(CLI::NonNegativeNumber);
  c.export_cmd->add_option("--steps", c.export_.steps, "Steps the deck runs")->check(CLI::Range(1LL, 1000000000LL));
  c.export_cmd
      ->add_option("--chunk", c.export_.chunk, "The deck runs in chunks of this many steps (one Loop time line each)")
      ->check(CLI::Range(1LL, 1000000000LL));
  c.export_cmd
      ->add_option(
          "--replicate", c.export_.replicate,
          "Copies of the particles along every periodic axis, the period as many times longer (LIGGGHTS 3.8's mesh "
          "walls abort in a periodic slab as thin as the sinkhole's; 2 copies run)")
      ->check(CLI::Range(1, 64));
  add_lift_options(c.export_cmd, c.export_.lift_wall, c.export_.lift_speed);

  c.aor_cmd = app.add_subcommand(
      "aor", "Angle of repose of the pile in a checkpoint (profile, cone and silhouette estimators)");
  c.aor_cmd->add_option("checkpoint", c.aor.checkpoint, "A run's checkpoint.h5")->required()->check(CLI::ExistingFile);
  c.aor_cmd->add_option("--axis", c.aor.axis, "A point on the pile axis, x y z (z = floor height), m")->expected(3);
  c.aor_cmd->add_option("--sectors", c.aor.sectors, "Azimuthal sectors of the profile estimator")
      ->check(CLI::Range(1, 360));
  c.aor_cmd->add_option("--band", c.aor.band_lo, "Lower edge of the flank band, fraction of the pile height")
      ->check(CLI::Range(0.0, 1.0));
  c.aor_cmd->add_option(
      "--photo", c.aor.photo,
      "Also write a synthetic side photograph of the pile (PNG, 0.1 mm per pixel), and print its scale "
      "and floor line for a [photo] table");
  c.aor_cmd->add_option("--photo-tilt", c.aor.photo_tilt, "Turn the synthetic camera by this many degrees");
  c.aor_cmd->add_option("--band-hi", c.aor.band_hi, "Upper edge of the flank band, fraction of the pile height")
      ->check(CLI::Range(0.0, 1.0));
}

// The subcommands of the studies of a parameter set: calibrate, sweep, sensitivity, scaling.
void add_study_commands(CLI::App& app, Commands& c) {
  c.calibrate_cmd = app.add_subcommand(
      "calibrate", "Fit friction parameters to a measured angle of repose (NLopt over lifting-cylinder tests)");
  c.calibrate_cmd
      ->add_option("config", c.calibrate.config,
                   "Study TOML file (see experiments/lifting_cylinder/*.toml); omit for the embedded default: fit "
                   "mu_r to 29 deg at mu_s = 0.4 on the reduced 30 mm test")
      ->check(CLI::ExistingFile);
  c.calibrate_cmd->add_option("-o,--out", c.calibrate.out_dir,
                              "Output directory (default: [output].directory of the config)");
  c.calibrate_cmd->add_flag("--resume", c.calibrate.resume,
                            "Continue from the evaluation logs in the output directory");
  c.calibrate_cmd->add_flag("-q,--quiet", c.calibrate.quiet, "No progress lines within an evaluation");
  c.sweep_cmd = app.add_subcommand("sweep", "Angle of repose over a list or grid of parameter values (CSV + PNG)");
  c.sweep_cmd->add_option("config", c.sweep.config, "Study TOML file with a [sweep] table")
      ->required()
      ->check(CLI::ExistingFile);
  c.sweep_cmd->add_option("-o,--out", c.sweep.out_dir, "Output directory (default: [output].directory of the config)");
  c.sweep_cmd->add_flag("--resume", c.sweep.resume, "Continue from sweep.log.h5 in the output directory");
  c.sweep_cmd->add_flag(
      "--redraw", c.sweep.redraw,
      "Write sweep.csv and the pictures again from the sweep.csv a finished run left there; runs nothing");
  c.sweep_cmd->add_flag("-q,--quiet", c.sweep.quiet, "No progress lines within an evaluation");
  c.sensitivity_cmd = app.add_subcommand(
      "sensitivity", "Which parameters matter: Morris elementary effects and Sobol indices of the angle of repose");
  c.sensitivity_cmd
      ->add_option("config", c.sensitivity.config,
                   "Study TOML file with a [sensitivity] table (experiments/sensitivity/)")
      ->required()
      ->check(CLI::ExistingFile);
  c.sensitivity_cmd->add_option("-o,--out", c.sensitivity.out_dir,
                                "Output directory (default: [output].directory of the config)");
  c.sensitivity_cmd->add_flag("--resume", c.sensitivity.resume,
                              "Continue from sensitivity.log.h5 in the output directory");
  c.sensitivity_cmd->add_flag(
      "--redraw", c.sensitivity.redraw,
      "Write the tables and pictures again from the points.csv a finished run left there; runs nothing");

  c.scaling_cmd = app.add_subcommand(
      "scaling",
      "Particle scaling: one sinkhole case at several scaling factors S, fields at T_c compared (section 5.3)");
  c.scaling_cmd
      ->add_option("config", c.scaling.config, "Scaling TOML file with a [scaling] table (experiments/scaling/)")
      ->required()
      ->check(CLI::ExistingFile);
  c.scaling_cmd->add_option("-o,--out", c.scaling.out_dir,
                            "Output directory (default: [output].directory of the config)");
  c.scaling_cmd
      ->add_option("-t,--threads", c.scaling.threads, "OpenMP threads per run (default: the case's, else all cores)")
      ->check(CLI::NonNegativeNumber);
  c.scaling_cmd->add_flag("-q,--quiet", c.scaling.quiet, "Only the summary of each run");

  c.campaign_cmd = app.add_subcommand(
      "campaign",
      "Every study of the paper in one resumable run: calibration, case and scaling ensembles, the findings' "
      "verdicts (REPORT.md, REPORT.pdf)");
  c.campaign_cmd->add_option("config", c.campaign.config, "Campaign TOML file (experiments/paper/campaign.toml)")
      ->required()
      ->check(CLI::ExistingFile);
  c.campaign_cmd->add_option("-o,--out", c.campaign.out_dir,
                             "Output directory (default: [output].directory of the config); run again to continue");
  c.campaign_cmd->add_flag("--report-only", c.campaign.report_only,
                           "Write the report from the realisations that have finished; run nothing");
  c.campaign_cmd->add_flag("-q,--quiet", c.campaign.quiet, "No lines from within the calibration");
  c.campaign_cmd->add_flag("--resume", c.campaign_resume,
                           "Accepted for the stop message's sake: a campaign always continues where it stopped");
  c.campaign_cmd
      ->add_option("--shard", c.campaign_shard,
                   "K/N: only every N-th ensemble from the K-th (a Slurm array task, experiments/cluster/); no report")
      ->type_name("K/N");
  c.campaign_cmd
      ->add_option("--only", c.campaign.only,
                   "Only these ensembles (a case; scaling/<study>, scaling/<study>/S2) and 'calibration'; no report")
      ->delimiter(',');
}

// The subcommands of PIV and the listings.
void add_other_commands(CLI::App& app, Commands& c) {
  c.piv_cmd =
      app.add_subcommand("piv", "Image correlation (GeoPIV-RG style) of an image sequence: displacement and strain");
  c.piv_cmd->add_option("config", c.piv.config, "PIV TOML file (see src/engine/piv_config.hpp, experiments/piv/)")
      ->required()
      ->check(CLI::ExistingFile);
  c.piv_cmd->add_option("-o,--out", c.piv.out_dir, "Output directory (default: [output].directory of the config)");

  c.models_cmd = app.add_subcommand("models", "List the contact models a config may name");
  c.inputs_cmd = app.add_subcommand("inputs", "Every experiment's inputs: unit, physical range, default, meaning");
  c.inputs_cmd->add_flag("--markdown", c.inputs_markdown, "As Markdown (docs/inputs.md)");
}

// Runs the subcommand the command line named.
int dispatch(const Commands& c) {
  const report::ScopedSink terminal(report::terminal());
  note_threads(c.run.threads), note_threads(c.bench.threads), note_threads(c.scaling.threads);
  if (*c.run_cmd) return engine::run_file(c.run);
  if (*c.sinkhole_report_cmd) return engine::run_case_report(c.sinkhole_report);
  if (*c.bench_cmd) return bench::run_bench(c.bench);
  if (*c.export_cmd) return engine::run_export(c.export_);
  if (*c.aor_cmd) return engine::run_aor(c.aor);
  if (*c.calibrate_cmd) return engine::run_calibrate(c.calibrate);
  if (*c.sweep_cmd) return engine::run_sweep(c.sweep);
  if (*c.sensitivity_cmd) return engine::run_sensitivity(c.sensitivity);
  if (*c.scaling_cmd) return engine::run_scaling(c.scaling);
  if (*c.campaign_cmd) {
    engine::CampaignOptions o = c.campaign;
    if (!c.campaign_shard.empty()) engine::parse_shard(c.campaign_shard, o);
    return engine::run_campaign(o);
  }
  if (*c.piv_cmd) return engine::run_piv(c.piv);
  if (*c.inputs_cmd) return engine::print_inputs(c.inputs_markdown);
  if (*c.models_cmd) {
    for (const auto& m : contact_models()) std::printf("%-22s %s\n", m.name.c_str(), m.description.c_str());
    return 0;
  }
  return 0;
}

// Runs fn; an error becomes its message on stderr and the exit status the README gives (2: the
// input, 3: the simulation, the output or the machine).
template <typename F>
int guarded(F&& fn) {
  try {
    return fn();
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
}

int run_main(int argc, char** argv) {
  CLI::App app{"demcal " DEMCAL_VERSION
               " - DEM calibration for granular soils.\n"
               "Embedded DEM core: Hertz-Mindlin contacts with Coulomb friction and EPSD2 rolling resistance\n"
               "(LIGGGHTS-compatible), walls, quasi-2D slabs, HDF5/XDMF output, checkpoint and resume.\n"
               "Run `demcal run` for the embedded default job, `demcal <command> --help` for details."};
  app.require_subcommand(1);
  // the kernels' clone, from DEMCAL_ISA or the CPU: a bad DEMCAL_ISA is bad input, said before any work
  std::string isa;
  if (const int rc = guarded([&] {
        isa = kernel_isa();
        return 0;
      });
      rc != 0)
    return rc;
  app.set_version_flag("--version", std::string(DEMCAL_VERSION) + " (kernels: " + isa + ")");
  Commands c;
  add_run_commands(app, c);
  add_tool_commands(app, c);
  add_study_commands(app, c);
  add_other_commands(app, c);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message (or the help); a bad command line is bad input: status 2, not CLI11's
    // own codes (105 for a config file that does not exist, 109 for an unknown option, ...)
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (*c.run_cmd || *c.calibrate_cmd || *c.sweep_cmd || *c.sensitivity_cmd || *c.scaling_cmd || *c.campaign_cmd)
    install_stop_handlers(argc, argv);
  return guarded([&] {
    const auto& group = calib::process_group();
    if (group.size > 1 && !*c.sweep_cmd && !*c.sensitivity_cmd && !*c.calibrate_cmd && !*c.campaign_cmd)
      throw InputError(
          "under mpirun only `demcal sweep`, `demcal sensitivity`, `demcal calibrate` and `demcal campaign` "
          "distribute their work over ranks; run this command as one process");
    return dispatch(c);
  });
}

}  // namespace

int main(int argc, char** argv) {
  // The stop handlers of the long commands at once, before MPI's start-up (a Ctrl-C in its first
  // half second, as a loaded machine takes, ended the run without a word); run_main installs them
  // again once the command line is parsed, for a subcommand named after other options.
  if (argc > 1)
    for (const char* long_command : {"run", "calibrate", "sweep", "sensitivity", "scaling", "campaign"})
      if (std::strcmp(argv[1], long_command) == 0) install_stop_handlers(argc, argv);
  try {
    demcal::calib::ProcessGroupScope mpi(argc, argv);
    return run_main(argc, argv);
  } catch (const demcal::InputError& e) {
    std::fprintf(stderr, "demcal: input error: %s\n", e.what());
    return 2;
  }
}
