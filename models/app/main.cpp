// sehdr: command-line entry point (docs/design.md §7).
//
//   sehdr run [--config FILE.yaml] [--set KEY=VALUE]... [--out DIR] [--frames N] [--vcd FILE]
//   sehdr redistribution --width W --height H --r-on R --c-a C --out DIR
//   sehdr characterize [--preset NAME] [--config F] [--set K=V]... --out DIR
//   sehdr spice [--config F] [--set K=V]... --window X,Y,W,H --out DIR [--frames N]
//   sehdr params            reference table of every configuration key
//   sehdr sweep --spec SPEC.yaml --out DIR [--engine local|parallel|slurm] [--jobs N] [--dry-run]
//   sehdr sweep --gather DIR
//   sehdr compare [--config F] [--set K=V]... --out DIR   HDR techniques side by side
#include "app/characterize_command.hpp"
#include "app/cli_checks.hpp"
#include "app/compare_command.hpp"
#include "app/exit_codes.hpp"
#include "app/fork_server.hpp"
#include "app/interrupts.hpp"
#include "app/redistribution_command.hpp"
#include "app/run_command.hpp"
#include "app/spice_command.hpp"
#include "app/sweep_command.hpp"
#include "config/param_registry.hpp"
#include "stimuli/image_header.hpp"

#include <CLI/CLI.hpp>
#include <systemc>

#include <cstdlib>
#include <iostream>
#include <string>

// stdout is for results (sehdr params), not for the SystemC banner, which the
// library prints before sc_main: hence a static initialiser.
static const int quiet_banner = setenv("SYSTEMC_DISABLE_COPYRIGHT_MESSAGE", "1", 0);

// The command line, after the once-per-process set-up of sc_main.  A sweep's
// fork server (app/fork_server.hpp) runs it in each forked child.
static int cli_main(int argc, char* argv[])
{
    // Before any thread starts: every later thread inherits the blocked signals.
    sehdr::app::install_interrupt_cleanup();

    CLI::App app{"sehdr: SystemC model of a single-exposure HDR smart image sensor, its FPGA and host tuner"};
    app.require_subcommand(1);

    sehdr::app::RunArgs run;
    auto* cmd_run = app.add_subcommand("run", "simulate frames of the closed loop (no --config: embedded default)");
    cmd_run->add_option("--config", run.config_file, "YAML configuration (SI units; unknown keys are errors)");
    cmd_run->add_option("--set", run.sets, "override a key by its dotted path, e.g. --set pixel.v_mid=0.9")->take_all();
    cmd_run->add_option("--out", run.out_dir, "output directory")->capture_default_str();
    cmd_run->add_option("--frames", run.frames, "frames to simulate (overrides run.frames)")
        ->check(sehdr::app::whole_number_at_least(1));
    cmd_run->add_option("--vcd", run.vcd, "VCD file: any path; relative paths are inside --out");
    cmd_run->add_flag("--quiet", run.quiet, "no progress on stderr");
    cmd_run->add_flag("--check", run.check, "validate the configuration and load the scene, then stop");
    cmd_run->add_option(
        "--start-cache", run.start_cache,
        "reuse the builtin scene and default probe choice computed by earlier runs in this directory (same outputs)");

    sehdr::app::RedistributionArgs rd;
    auto* cmd_rd = app.add_subcommand("redistribution", "RC redistribution timing testbench (step test)");
    cmd_rd->add_option("--width", rd.width, "array columns")->required();
    cmd_rd->add_option("--height", rd.height, "array rows")->required();
    cmd_rd->add_option("--r-on", rd.r_on_ohm, "switch on-resistance (Ohm)")->required();
    cmd_rd->add_option("--c-a", rd.c_a_f, "Va node capacitance (F)")->required();
    cmd_rd->add_option("--out", rd.out_dir, "output directory")->required();

    sehdr::app::CharacterizeArgs ch;
    auto* cmd_ch =
        app.add_subcommand("characterize", "EMVA 1288 characterization in linear test mode, and the HDR DR figures");
    cmd_ch->add_option("--preset", ch.preset, "preset (prototype)");
    cmd_ch->add_option("--config", ch.config_file, "YAML configuration applied after the preset");
    cmd_ch->add_option("--set", ch.sets, "override a key by its dotted path")->take_all();
    cmd_ch->add_option("--out", ch.out_dir, "output directory")->required();
    cmd_ch->add_flag("--quiet", ch.quiet, "no progress on stderr");

    sehdr::app::SweepArgs sw;
    auto* cmd_sw =
        app.add_subcommand("sweep", "design-space sweep: one `sehdr run` per point, results in DIR/sweep.csv");
    cmd_sw->add_option("--spec", sw.spec_file, "sweep specification (YAML: base, set, grid, zip, random, objectives)");
    cmd_sw->add_option("--out", sw.out_dir, "sweep directory (a rerun with the same spec resumes)");
    cmd_sw->add_option("--engine", sw.engine, "local | parallel (GNU parallel) | slurm (sbatch --array)")
        ->capture_default_str();
    cmd_sw->add_option("--jobs", sw.engine_opts.jobs, "points at once (local: default all cores; slurm: array limit)")
        ->check(sehdr::app::whole_number_at_least(0));
    cmd_sw->add_flag("--dry-run", sw.dry_run, "print the points (CSV) and start nothing");
    cmd_sw->add_option("--gather", sw.gather_dir, "collect DIR/sweep.csv and the plots after the points ran");
    cmd_sw->add_option("--run-point", sw.run_point_dir, "run one point DIR/points/<id> (what every engine runs)");
    cmd_sw->add_option("--threads", sw.threads, "with --run-point: run.threads of the point")
        ->check(sehdr::app::whole_number_at_least(0));
    cmd_sw->add_flag("--retry-failed", sw.retry_failed, "rerun the failed points too");
    cmd_sw->add_flag("--no-plots", sw.no_plots, "write sweep.csv only (no plots, no index page)");
    cmd_sw->add_flag("--quiet", sw.engine_opts.quiet, "no progress on stderr");
    cmd_sw->add_flag("--fresh-processes", sw.engine_opts.fresh_processes,
                     "local: exec every point's sehdr run afresh (default: fork a pre-started sehdr, same results)");
    cmd_sw->add_option("--sshlogin", sw.engine_opts.sshlogins, "parallel: passed to GNU parallel (repeatable)")
        ->allow_extra_args(false);
    cmd_sw->add_option("--partition", sw.engine_opts.partition, "slurm: sbatch --partition");
    cmd_sw->add_option("--account", sw.engine_opts.account, "slurm: sbatch --account");
    cmd_sw->add_option("--time", sw.engine_opts.time_limit, "slurm: sbatch --time per point");
    cmd_sw
        ->add_option("--sbatch-arg", sw.engine_opts.sbatch_args,
                     "slurm: one more sbatch option, as --sbatch-arg=--mem=1G (repeatable)")
        ->allow_extra_args(false);
    cmd_sw->add_flag("--wait", sw.engine_opts.wait, "slurm: wait for the array (sbatch --wait), then gather");
    sehdr::app::CompareArgs cmp;
    auto* cmd_cmp =
        app.add_subcommand("compare", "one scene through every HDR technique: TMQI, clipping, contrast, energy");
    cmd_cmp->add_option("--config", cmp.config_file, "YAML configuration (no --config: embedded default)");
    cmd_cmp->add_option("--set", cmp.sets, "override a key by its dotted path")->take_all();
    cmd_cmp->add_option("--out", cmp.out_dir, "output directory")->required();
    cmd_cmp
        ->add_option("--exposure-ratios", cmp.exposure_ratios,
                     "multi_exposure: exposures as multiples of the metered one")
        ->delimiter(',')
        ->capture_default_str();
    cmd_cmp
        ->add_option("--display-gamma", cmp.display_gamma,
                     "display gamma applied to raw sensor codes before scoring (1 = raw codes)")
        ->capture_default_str();
    cmd_cmp->add_option("--dual-ratio", cmp.dual_ratio, "dual_exposure: large/small photodiode sensitivity ratio")
        ->capture_default_str();
    cmd_cmp->add_option("--grid", cmp.grid, "fixed_best: T_adj grid points (0 and octaves up to T_max)")
        ->capture_default_str();
    cmd_cmp->add_option("--loop-frames", cmp.loop_frames, "closed-loop policies: frames simulated")
        ->check(sehdr::app::whole_number_at_least(1))
        ->capture_default_str();
    cmd_cmp
        ->add_option("--motion-frame", cmp.motion_frame,
                     "moving scenes: the multi-exposure burst captures frames F, F+1, ...")
        ->capture_default_str();
    cmd_cmp->add_option(
        "--stack", cmp.stack_dir,
        "exposure stack folder (exposures.txt + images): its radiance is the scene, its real captures a baseline");
    cmd_cmp->add_option("--techniques", cmp.only, "only these techniques (comma-separated)")->delimiter(',');
    cmd_cmp->add_flag("--quiet", cmp.quiet, "no progress on stderr");
    sehdr::app::SpiceArgs sp;
    auto* cmd_sp = app.add_subcommand("spice", "the same window of the array in ngspice and in the model, compared");
    cmd_sp->add_option("--config", sp.config_file, "YAML configuration (no --config: embedded default)");
    cmd_sp->add_option("--set", sp.sets, "override a key by its dotted path")->take_all();
    cmd_sp->add_option("--window", sp.window, "X,Y,W,H: the window, in pixels of the configured array")->required();
    cmd_sp->add_option("--out", sp.out_dir, "output directory")->required();
    cmd_sp->add_option("--frames", sp.frames, "frames simulated by both (default 1)");
    cmd_sp->add_option("--cells", sp.cells, "cell library included instead of the behavioural sehdr_cells.lib");
    cmd_sp->add_option("--max-step", sp.max_step_s, "ngspice maximum time step (s; default: automatic)");
    cmd_sp->add_option("--timeout", sp.timeout_s, "ngspice wall-clock limit (s)")->capture_default_str();
    cmd_sp->add_flag("--quiet", sp.quiet, "no progress on stderr");

    auto* cmd_params = app.add_subcommand("params", "print the reference table of every configuration key");

    if (argc > 1 && argv[1][0] != '-') {
        // CLI11 would say only "the following argument was not expected".
        std::string known;
        bool found = false;
        for (const auto* sc : app.get_subcommands({})) {
            known += (known.empty() ? "" : ", ") + sc->get_name();
            found = found || sc->get_name() == argv[1];
        }
        if (!found) {
            std::cerr << "sehdr: error: unknown command '" << argv[1] << "' (commands: " << known << ")\n";
            return 2;
        }
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);  // --help: its text, exit 0
        // One line naming the option (CLI11 would add a second "Run with --help" line).
        std::cerr << "sehdr: error: " << e.what() << " (--help lists the options)\n";
        return 2;
    }
    if (*cmd_run) return sehdr::app::run_simulation(run);
    if (*cmd_sw) return sehdr::app::run_sweep_command(sw);
    if (*cmd_cmp) return sehdr::app::run_compare(cmp);
    if (*cmd_sp) return sehdr::app::run_spice_command(sp);
    if (*cmd_ch) return sehdr::app::run_characterize_command(ch);
    if (*cmd_params) {
        std::cout << sehdr::app::params_markdown();
        return 0;
    }
    if (*cmd_rd) return sehdr::app::report_failures([&] { return sehdr::app::run_redistribution(rd); });
    return 2;
}

int sc_main(int argc, char* argv[])
{
    (void)quiet_banner;
    // OpenCV 4.6 refuses OpenEXR unless asked; the outputs and scene files need it.
    setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0);
    // Formats whose header sehdr does not read itself (BMP, PFM, JPEG, ...) are
    // held to the same scene limit by OpenCV's decoder, before it allocates.
    setenv("OPENCV_IO_MAX_IMAGE_PIXELS", std::to_string(sehdr::stimuli::max_scene_pixels).c_str(), 1);
    sc_core::sc_set_time_resolution(1, sc_core::SC_PS);
    sc_core::sc_report_handler::set_actions("/IEEE_Std_1666/deprecated", sc_core::SC_DO_NOTHING);
    sc_core::sc_report_handler::set_actions(sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
    if (argc == 2 && std::string(argv[1]) == sehdr::app::kForkServerArg) return sehdr::app::serve_forks(cli_main);
    if (argc > 1 && std::string(argv[1]) == "run")
        sehdr::app::prepare_heap_for_planes();  // as a forked sweep point has it
    return cli_main(argc, argv);
}
