"""Command-line interface: ``acc-sumo`` (also ``python -m acc_sumo``)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from acc_sumo.safety import AUTHORITY_PROFILES

if TYPE_CHECKING:
    from acc_sumo.traffic.sumo import GuiOptions

# The choices of the options, written out: building the parser (and ``acc-sumo --help``) then
# imports none of the heavy modules (pandas, scipy, libsumo, pydantic: about 1 s); each command
# imports what it runs. tests/test_cli_lazy.py holds these equal to the modules' own.
CONTROLLERS: tuple[str, ...] = (
    "lqr",
    "constant",
    "dynamic",
    "sumo-acc",
    "sumo-cacc",
    "sumo-idm",
    "sumo-eidm",
    "sumo-krauss",
)
"""``acc_sumo.controller.CONTROLLERS``: our follow laws, then SUMO's own models."""
SUMO_PEERS: tuple[str, ...] = CONTROLLERS[3:]
"""``acc_sumo.controller.SUMO_PEERS``: the controllers that are SUMO's own models."""
SOLVERS: tuple[str, ...] = ("osqp", "daqp")
"""``acc_sumo.controller.SOLVERS``: the QP back-ends."""
SENSORS: tuple[str, ...] = ("fusion", "ideal")
"""``acc_sumo.simulation.SENSORS``."""
SUMO_OUTPUTS: tuple[str, ...] = ("fcd", "tripinfo", "collisions")
"""``acc_sumo.traffic.sumo.SUMO_OUTPUTS``: SUMO's own outputs of ``--sumo-output``."""

MAX_WEIGHT = 1e6
"""Largest accepted MPC weight: beyond it the QP's Hessian is too ill-conditioned to solve (and
NaN or infinity would make every solve fail)."""
EXIT_BAD_INPUT = 2
"""Exit code for every user input problem (malformed scenario, unwritable output, ...)."""


class UserInputError(Exception):
    """A problem with what the user gave us; reported as one line, exit code 2."""


def _prepare_out_dir(
    path: Path, command: str | None = None, force: bool = False, override: str = "--force"
) -> Path:
    """Create ``path`` and check it is writable, before any simulation time is spent.

    With ``command``, the output-folder rule of :mod:`acc_sumo.studies.output` applies first: a
    non-empty folder that ``command`` did not make is refused unless ``force`` (``override``
    names the options that allow it, for the message), and a folder it makes is marked.
    """
    from acc_sumo.studies.output import FolderRefused, check_output_folder, mark_output_folder

    if command is not None:
        try:
            check_output_folder(path, command, force)
        except FolderRefused as refused:
            raise UserInputError(
                f"--out {path}: {refused}; choose a new or empty folder, or pass {override} to "
                "write there anyway (files of other names are kept)"
            ) from None
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".write-test"
        probe.write_text("")
        probe.unlink()
        if command is not None:
            mark_output_folder(path, command)
    except OSError as error:
        reason = error.strerror or str(error)
        raise UserInputError(f"--out {path}: cannot write there ({reason})") from None
    return path


def _command_run(args: argparse.Namespace) -> int:
    from acc_sumo.scenario import load_scenario
    from acc_sumo.simulation import SimulationSettings, run_scenario
    from acc_sumo.studies.output import copy_scenario, portable_path
    from acc_sumo.traffic.sumo import SumoOutputs

    scenario = load_scenario(args.scenario)
    out_default = Path("results") / f"{Path(args.scenario).stem}_{args.controller}"
    if args.weights is not None and args.controller != "constant":
        raise UserInputError("--weights sets the constant MPC's weights: use --controller constant")
    out = _prepare_out_dir(Path(args.out) if args.out else out_default, "run", args.force)
    settings = SimulationSettings(
        controller=args.controller,
        sensors=args.sensors,
        solver=args.solver,
        constant_weights=args.weights,
        limit_to_set_speed=args.limit_to_set_speed,
        authority=args.authority,
        aeb=True if args.aeb else None,
        sumo_outputs=SumoOutputs(out, args.sumo_output),
        gui=_gui_options(args, scenario.duration_s),
    )
    progress = None
    bar = None
    if not args.quiet:
        from tqdm import tqdm

        bar = tqdm(
            total=scenario.duration_s,
            unit="sim s",
            desc=Path(args.scenario).stem,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} sim s "
            "[{elapsed}<{remaining}]",
            file=sys.stderr,
            leave=False,
            disable=None,
            mininterval=0.2,
        )

        def progress(t_s: float) -> None:
            bar.update(min(t_s, scenario.duration_s) - bar.n)

    try:
        result = run_scenario(scenario, settings, progress)
    finally:
        if bar is not None:
            bar.close()
    source = {"scenario_file": portable_path(args.scenario, Path.cwd(), out)}
    metrics = {**source, **result.metrics}
    result.write(out, source)
    copy_scenario(args.scenario, out / "scenario.toml")
    _print_sumo_warnings(result.sumo_log, out)
    if not args.quiet:
        _print_summary(metrics, out)
    return 0


SHOWN_SUMO_WARNINGS = 3
"""How many of SUMO's warnings ``run`` prints; all of them are in ``DIR/sumo.log``."""


def _print_sumo_warnings(lines: tuple[str, ...], out: Path) -> None:
    for line in lines[:SHOWN_SUMO_WARNINGS]:
        print(f"SUMO: {line}", file=sys.stderr)
    if len(lines) > SHOWN_SUMO_WARNINGS:
        more = len(lines) - SHOWN_SUMO_WARNINGS
        print(f"SUMO: ... {more} more in {out / 'sumo.log'}", file=sys.stderr)


def _print_summary(metrics: dict, out: Path) -> None:
    """What ran, how it ended, the headline metrics, and where the files are."""
    from acc_sumo.metrics import SUMMARY_KEYS

    print(
        f"{metrics['scenario']}: controller {metrics['controller']}, sensors "
        f"{metrics['sensors']}, preset {metrics['preset']}, {metrics['sim_time_s']:.2f} s "
        f"simulated in {metrics['wall_time_s']:.2f} s"
    )
    if metrics["collision"]:
        who, when = metrics["collision_with"], metrics["collision_t_s"]
        print(f"  COLLISION with {who} at t = {when:.2f} s")
    keys = [*SUMMARY_KEYS, "ended_by"]
    width = max(map(len, keys))
    for key in keys:
        value = metrics[key]
        text = f"{value:.3f}" if isinstance(value, float) else str(value)
        print(f"  {key:<{width}}  {text}")
    print(f"wrote {out / 'trace.parquet'} and {out / 'metrics.json'}")


def _weights(text: str) -> tuple[float, float, float]:
    """Parse ``--weights Q_D,Q_V,Q_A``."""
    try:
        values = tuple(float(part) for part in text.split(","))
    except ValueError:
        values = ()
    if len(values) != 3 or not all(0.0 <= v <= MAX_WEIGHT for v in values):
        raise argparse.ArgumentTypeError(
            f"expected three finite numbers from 0 to {MAX_WEIGHT:g}, Q_d,Q_v,Q_a "
            f"(e.g. 10,10,25), got {text!r}"
        )
    return values  # type: ignore[return-value]


def _gui_options(args: argparse.Namespace, duration_s: float) -> GuiOptions | None:
    """``--gui`` with ``--screenshot FILE`` at ``--screenshot-at`` times (default: the end)."""
    from acc_sumo.traffic.sumo import GuiOptions

    if args.screenshot is not None and not args.gui:
        raise UserInputError("--screenshot needs --gui (sumo-gui draws the picture)")
    if not args.gui:
        return None
    if args.screenshot is None:
        return GuiOptions()
    times = args.screenshot_at or (duration_s,)
    base = Path(args.screenshot)
    if len(times) == 1:
        return GuiOptions(screenshots=((times[0], base),))
    shots = tuple((t, base.with_name(f"{base.stem}_t{t:g}{base.suffix}")) for t in times)
    return GuiOptions(screenshots=shots)


def _times(text: str) -> tuple[float, ...]:
    """Parse ``--screenshot-at 5,10.5``: times in seconds, increasing."""
    try:
        values = tuple(float(part) for part in text.split(","))
    except ValueError:
        values = ()
    if not values or any(not 0.0 <= v < 1e6 for v in values) or list(values) != sorted(values):
        raise argparse.ArgumentTypeError(f"expected increasing times in s, e.g. 5,10; got {text!r}")
    return values


def _sumo_output_list(text: str) -> tuple[str, ...]:
    """Parse ``--sumo-output fcd,tripinfo,collisions``."""
    kinds = tuple(k.strip() for k in text.split(",") if k.strip())
    unknown = sorted(set(kinds) - set(SUMO_OUTPUTS))
    if unknown or not kinds:
        raise argparse.ArgumentTypeError(
            f"unknown SUMO output {', '.join(unknown) or '(none given)'}; "
            f"choose from {', '.join(SUMO_OUTPUTS)}"
        )
    return kinds


def _positive_int(text: str) -> int:
    """Parse a whole number >= 1."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}")
    return value


def _command_bench(args: argparse.Namespace) -> int:
    if args.loop:
        return _command_bench_loop(args)
    from acc_sumo.studies.bench import main as bench_main

    bench_main(n_states=args.states, seed=args.seed)
    return 0


def _command_bench_loop(args: argparse.Namespace) -> int:
    from acc_sumo.scenario import load_scenario
    from acc_sumo.simulation import SimulationSettings
    from acc_sumo.studies.bench import main_loop

    scenario = load_scenario(args.scenario)
    if args.json is not None:
        _prepare_out_dir(args.json.parent)
    settings = SimulationSettings(controller=args.controller, sensors=args.sensors)
    main_loop(scenario, settings, args.steps, args.json)
    return 0


def _command_fuzzy_figures(args: argparse.Namespace) -> int:
    from acc_sumo.figures.fuzzy import plot_membership_functions, plot_output_surfaces

    out = _prepare_out_dir(Path(args.out), "fuzzy-figures", args.force)
    for path in (
        plot_membership_functions(out / "fuzzy_membership.png"),
        plot_output_surfaces(out / "fuzzy_surfaces.png"),
    ):
        print(f"wrote {path}")
    return 0


def _command_fusion_figure(args: argparse.Namespace) -> int:
    from acc_sumo.figures.fusion import FusionGates, plot_fusion
    from acc_sumo.metrics import SENSING_SOURCES
    from acc_sumo.scenario import load_scenario
    from acc_sumo.simulation import SimulationSettings, run_scenario

    scenario = load_scenario(args.scenario)
    out = _prepare_out_dir(Path(args.out), "fusion-figure", args.force)
    result = run_scenario(scenario, SimulationSettings(controller=args.controller))
    result.write(out)
    gates = FusionGates.of(scenario.sensors)
    figure = plot_fusion(result.trace, out / "fusion.png", scenario.title, gates)
    keys = [
        f"{s}_{m}" for s in SENSING_SOURCES for m in ("long_rmse_m", "lat_rmse_m", "lost_fraction")
    ]
    for key in keys:
        value = result.metrics.get(key)
        print(f"  {key:<22} {value:.3f}" if isinstance(value, float) else f"  {key:<22} {value}")
    print(f"wrote {figure}")
    return 0


def _controller_list(text: str) -> list[str]:
    """``--controllers a,b,c``, each a known follow law."""
    controllers = [c.strip() for c in text.split(",") if c.strip()]
    unknown = sorted(set(controllers) - set(CONTROLLERS))
    if unknown or not controllers:
        raise UserInputError(
            f"--controllers: unknown {', '.join(unknown) or '(none given)'}; "
            f"choose from {', '.join(list(CONTROLLERS))}"
        )
    return controllers


def _command_check(args: argparse.Namespace) -> int:
    from acc_sumo.studies.check import SafetyChoice, check_main
    from acc_sumo.studies.progress import ProgressBar

    controllers = _controller_list(args.controllers)
    out = _prepare_out_dir(Path(args.out), "check", args.force)
    progress = None if args.quiet else ProgressBar("check")
    from acc_sumo.studies.batch import BatchError

    safety = SafetyChoice(args.authority, args.aeb)
    suite = Path(args.suite)
    try:
        return check_main(suite, controllers, out, args.sensors, args.workers, progress, safety)
    except BatchError as error:
        raise UserInputError(str(error)) from None


def _command_schema(args: argparse.Namespace) -> int:
    from acc_sumo.scenario.schema import write_schemas

    out = _prepare_out_dir(Path(args.out), "schema", args.force)
    for path in write_schemas(out):
        print(f"wrote {path}")
    return 0


def _command_compare(args: argparse.Namespace) -> int:
    from acc_sumo.scenario import load_scenario
    from acc_sumo.studies.compare import compare_main
    from acc_sumo.studies.progress import ProgressBar

    controllers = [c.strip() for c in args.controllers.split(",") if c.strip()]
    unknown = sorted(set(controllers) - set(CONTROLLERS))
    if unknown or not controllers:
        raise UserInputError(
            f"--controllers: unknown {', '.join(unknown) or '(none given)'}; "
            f"choose from {', '.join(list(CONTROLLERS))}"
        )
    for path in args.scenarios:
        load_scenario(path)  # every file checked before any simulation time is spent
    out = _prepare_out_dir(Path(args.out), "compare", args.force)
    return compare_main(
        [Path(p) for p in args.scenarios],
        controllers,
        out,
        sensors=args.sensors,
        solver=args.solver,
        progress=None if args.quiet else ProgressBar("compare"),
        safety=(args.authority, True if args.aeb else None),
    )


def _command_paper(args: argparse.Namespace) -> int:
    from acc_sumo.studies.paper import run_paper
    from acc_sumo.studies.progress import ProgressBar

    out = _prepare_out_dir(Path(args.out), "paper", args.force)
    try:
        report = run_paper(
            out,
            progress=None if args.quiet else ProgressBar("paper", unit="case"),
            scenarios=Path(args.scenarios) if args.scenarios else None,
        )
    except FileNotFoundError as error:
        raise UserInputError(str(error)) from None
    print(f"wrote {report} and the figures beside it")
    return 0


def _r_grid(text: str) -> tuple[float, ...]:
    """``--grid 1,0.5,0.25``: values of the relaxation coefficient r."""
    try:
        return tuple(float(part) for part in text.split(",") if part.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated numbers such as 1,0.5,0.25, got {text!r}"
        ) from None


def _command_calibrate(args: argparse.Namespace) -> int:
    from acc_sumo.studies.batch import BatchError
    from acc_sumo.studies.calibrate import (
        CHOICE_RULE,
        DEFAULT_GRID,
        check_grid,
        run_calibration,
    )
    from acc_sumo.studies.progress import ProgressBar

    grid = args.grid or DEFAULT_GRID
    try:
        check_grid(grid, args.seeds, args.output_r)
    except ValueError as error:
        raise UserInputError(str(error)) from None
    if args.workers is not None and args.workers < 1:
        raise UserInputError(f"--workers must be at least 1, got {args.workers}")
    out = _prepare_out_dir(Path(args.out), "calibrate", args.force)
    progress = None if args.quiet else ProgressBar("calibrate", disable=False)
    try:
        _table, chosen, constrained = run_calibration(
            out,
            grid,
            args.seeds,
            workers=args.workers,
            progress=progress,
            scenarios=Path(args.scenarios) if args.scenarios else None,
            output_r=args.output_r,
        )
    except (FileNotFoundError, BatchError) as error:
        raise UserInputError(str(error)) from None
    finally:
        if progress is not None:
            progress.close()
    rule = CHOICE_RULE if constrained else "lowest score: no grid point keeps the claims"
    print(
        f"chosen r = {chosen['r']:g} ({rule}): score {chosen['score']:.3f}, Table 3 max-jerk "
        f"ordering in {chosen['table3_max_jerk_seeds_held']} of {chosen['table3_seeds']} seeds; "
        f"set {'FIT_INPUT' if args.output_r is not None else 'CALIBRATED'}_RELAXATION in "
        "acc_sumo/controller/presets.py to use it"
    )
    print(f"wrote {out / 'calibration.md'}, calibration.csv/.parquet and the figures beside it")
    return 0


def _command_batch(args: argparse.Namespace) -> int:
    from acc_sumo.studies.batch import BatchError, BatchInterrupted, batch_main
    from acc_sumo.studies.progress import ProgressBar

    if args.workers is not None and args.workers < 1:
        raise UserInputError(f"--workers must be at least 1, got {args.workers}")
    out = _prepare_out_dir(
        Path(args.out), "batch", args.force or args.resume, override="--resume or --force"
    )
    progress = None if args.quiet else ProgressBar("batch", disable=False)
    try:
        try:
            return batch_main(
                Path(args.sweep),
                out,
                workers=args.workers,
                scheduler=args.scheduler,
                resume=args.resume,
                retry_failed=args.retry_failed,
                traces=args.traces,
                progress=progress,
            )
        finally:
            if progress is not None:
                progress.close()  # a bar cut short ends before the line below
    except BatchError as error:
        raise UserInputError(str(error)) from None
    except BatchInterrupted as stopped:
        print(f"acc-sumo: {stopped}", file=sys.stderr)
        return stopped.exit_code
    except KeyboardInterrupt:  # while the sweep file was read: nothing ran yet
        print("acc-sumo: interrupted before any run started", file=sys.stderr)
        return 130


def _command_summarize(args: argparse.Namespace) -> int:
    from acc_sumo.studies.batch import BatchError, summarize_main

    try:
        return summarize_main(Path(args.out))
    except BatchError as error:
        raise UserInputError(str(error)) from None


def _add_run_parser(commands: argparse._SubParsersAction) -> None:
    run = commands.add_parser(
        "run",
        help="simulate one scenario in closed loop",
        description="Simulate one scenario file in closed loop and write DIR/trace.parquet "
        "(one row per control step), DIR/metrics.json and a copy of the scenario.",
    )
    run.add_argument("scenario", help="scenario TOML file, e.g. scenarios/cut_in/paper_fig7.toml")
    run.add_argument(
        "--controller",
        choices=list(CONTROLLERS),
        default="lqr",
        help="follow-mode (FC) upper controller: 'lqr' (Eq. 12), 'constant' (constant-weight "
        "MPC) or 'dynamic' (fuzzy-weight MPC); or a SUMO model driving the ego as a peer "
        "('sumo-acc', 'sumo-cacc', 'sumo-idm', 'sumo-eidm', 'sumo-krauss'; no plant, no "
        "sensors; [ego] sumo_model sets its parameters) (default: %(default)s)",
    )
    run.add_argument(
        "--solver",
        choices=SOLVERS,
        default=None,
        help="QP back-end of the MPC controllers (default: the measured best)",
    )
    run.add_argument(
        "--weights",
        type=_weights,
        metavar="Q_D,Q_V,Q_A",
        help="constant MPC weights instead of the preset's (e.g. 10,10,25 as in the paper's "
        "Fig. 12)",
    )
    run.add_argument(
        "--sensors",
        choices=SENSORS,
        default="fusion",
        help="perception: 'fusion' is radar + camera through preprocessing and decision-level "
        "fusion ([sensors] fusion_rule: the highway rule by default, or the paper's Eq. 8); "
        "'ideal' gives the controller SUMO's ground truth (default: %(default)s)",
    )
    run.add_argument(
        "--out", metavar="DIR", help="output folder (default: results/<scenario>_<controller>)"
    )
    run.add_argument(
        "--limit-to-set-speed",
        action="store_true",
        help="production behaviour: never exceed the set speed while following "
        "(the paper's FC mode may)",
    )
    run.add_argument(
        "--force",
        action="store_true",
        help="write into DIR even if it holds files acc-sumo did not write there, or another "
        "command's outputs (files of other names are kept)",
    )
    run.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    _add_sumo_output_option(run)
    _add_gui_options(run)
    _add_safety_options(run)
    run.set_defaults(handler=_command_run)


def _add_bench_parser(commands: argparse._SubParsersAction) -> None:
    bench = commands.add_parser(
        "bench",
        help="time one MPC step per QP back-end (medians, p99, ratios, accuracy)",
        description="Time one MPC step (weights + QP update + solve) per QP back-end on random "
        "states and compare each first move with an exact solution.",
    )
    bench.add_argument(
        "--states", type=_positive_int, default=2000, help="random states (default: 2000)"
    )
    bench.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    loop = bench.add_argument_group(
        "closed loop (--loop)",
        "time every block of one closed-loop run (sensors, preprocessing, fusion, fuzzy "
        "weights, QP assembly and solve per back-end, safety, lower controller, plant, trace) "
        "against SUMO alone with the same vehicles, and SUMO with the ego on sumo-acc",
    )
    loop.add_argument("--loop", action="store_true", help="benchmark the closed loop")
    loop.add_argument(
        "--scenario",
        type=Path,
        default=Path("scenarios/cut_in/paper_fig7.toml"),
        help="scenario TOML file (default: scenarios/cut_in/paper_fig7.toml)",
    )
    loop.add_argument(
        "--steps", type=_positive_int, default=None, help="at most this many control steps"
    )
    loop.add_argument(
        "--controller",
        choices=[c for c in CONTROLLERS if c not in SUMO_PEERS],
        default="dynamic",
        help="follow law (default: dynamic)",
    )
    loop.add_argument("--sensors", choices=SENSORS, default="fusion", help="default: fusion")
    loop.add_argument("--json", type=Path, default=None, help="also write the result as JSON")
    bench.set_defaults(handler=_command_bench)


def _add_fuzzy_figures_parser(commands: argparse._SubParsersAction) -> None:
    figures = commands.add_parser(
        "fuzzy-figures",
        help="plot the fuzzy scheduler's membership functions and output surfaces",
        description="Write the membership functions (paper Fig. 3) and the three output "
        "surfaces over (dd, dv) (paper Fig. 4) as PNG files.",
    )
    figures.add_argument(
        "--out",
        metavar="DIR",
        default="results/figures",
        help="output folder (default: %(default)s)",
    )
    figures.add_argument(
        "--force", action="store_true", help="write into a non-empty folder acc-sumo did not make"
    )
    figures.set_defaults(handler=_command_fuzzy_figures)


def _add_fusion_figure_parser(commands: argparse._SubParsersAction) -> None:
    fusion = commands.add_parser(
        "fusion-figure",
        help="run a scenario with the fused sensors and plot radar, camera and fused vs truth",
        description="Run a scenario with radar + camera fusion and plot the estimates of its "
        "reference object (the first pedestrian, else the in-path target) against the truth, "
        "like the paper's Fig. 10-11; prints the RMSE and lost-frame share per source.",
    )
    fusion.add_argument(
        "scenario",
        nargs="?",
        default="scenarios/fusion/person_crossing.toml",
        help="scenario TOML file (default: %(default)s)",
    )
    fusion.add_argument(
        "--controller",
        choices=list(CONTROLLERS),
        default="lqr",
        help="follow-mode controller (default: %(default)s)",
    )
    fusion.add_argument(
        "--out",
        metavar="DIR",
        default="results/fusion",
        help="output folder (default: %(default)s)",
    )
    fusion.add_argument(
        "--force", action="store_true", help="write into a non-empty folder acc-sumo did not make"
    )
    fusion.set_defaults(handler=_command_fusion_figure)


def _add_compare_parser(commands: argparse._SubParsersAction) -> None:
    comparison = commands.add_parser(
        "compare",
        help="run several controllers on scenarios; tables and paper-layout figures",
        description="Run every (scenario, controller) pair and write, per scenario, each "
        "trace, comparison.csv / comparison.md (one row per metric, one column per controller, "
        "the best value marked) and comparison.png in the paper's layout (speed, acceleration, "
        "inter distance with safe distance, distance error, dynamic weights).",
    )
    comparison.add_argument("scenarios", nargs="+", metavar="SCENARIO", help="scenario files")
    _add_controllers_and_sensors(comparison)
    comparison.add_argument(
        "--solver", choices=SOLVERS, default=None, help="QP back-end of the MPC controllers"
    )
    comparison.add_argument(
        "--out",
        metavar="DIR",
        default="results/compare",
        help="output folder (default: %(default)s)",
    )
    comparison.add_argument(
        "--force",
        action="store_true",
        help="write into DIR even if it holds files acc-sumo did not write there, or another "
        "command's outputs (files of other names are kept)",
    )
    comparison.add_argument("--quiet", action="store_true", help="no progress bar")
    _add_safety_options(comparison)
    comparison.set_defaults(handler=_command_compare)


def _add_paper_parser(commands: argparse._SubParsersAction) -> None:
    paper = commands.add_parser(
        "paper",
        help="regenerate every figure and table of the paper, and REPORT.md",
        description="Run the paper's cases (Fig. 3-4, 7, 8, 10-11, 12, 13 and Table 3) and "
        "write their figures, comparison tables and a REPORT.md that sets our numbers beside "
        "the paper's and judges each of its claims.",
    )
    paper.add_argument(
        "--out", metavar="DIR", default="results/paper", help="output folder (default: %(default)s)"
    )
    paper.add_argument(
        "--scenarios",
        metavar="DIR",
        default=None,
        help="folder of the project's scenario files (default: ./scenarios)",
    )
    paper.add_argument(
        "--force",
        action="store_true",
        help="write into DIR even if it holds files acc-sumo did not write there, or another "
        "command's outputs (files of other names are kept)",
    )
    paper.add_argument("--quiet", action="store_true", help="no progress bar")
    paper.set_defaults(handler=_command_paper)


def _add_calibrate_parser(commands: argparse._SubParsersAction) -> None:
    calibrate = commands.add_parser(
        "calibrate",
        help="calibrate the MPC's relaxation coefficients r (Eq. 22) against the paper's numbers",
        description="Run the paper's MPC cases (Fig. 7, Fig. 8 with ideal sensing; Table 3 with "
        "the fused sensors) over a grid of r, score each value by the mean |ln(ours/paper)| "
        "over the 16 constant/dynamic MPC numbers the paper prints, write the table and "
        "figures, and print the chosen r (the lowest score among the values of r that keep "
        "the paper's Fig. 7/8 claims and its Table 3 max-jerk claim in >= 70 % of the seeds).",
    )
    calibrate.add_argument(
        "--out",
        metavar="DIR",
        default="results/paper/calibration",
        help="output folder (default: %(default)s)",
    )
    calibrate.add_argument(
        "--grid",
        type=_r_grid,
        default=None,
        metavar="R,R,...",
        help="values of r to try, comma-separated (default: 1 down to 0.07)",
    )
    calibrate.add_argument(
        "--seeds",
        type=int,
        default=10,
        metavar="N",
        help="Table 3 seeds 1..N for the ordering counts; seed 1 is scored (default: 10)",
    )
    calibrate.add_argument(
        "--output-r",
        type=float,
        default=None,
        metavar="R",
        help="hold the output families dd, dv, v at r = R and calibrate only the input "
        "families du, u (the *-fit presets: --output-r 1); default: one r for all five",
    )
    calibrate.add_argument(
        "--workers", type=int, default=None, metavar="N", help="worker processes (default: CPUs)"
    )
    calibrate.add_argument(
        "--scenarios",
        metavar="DIR",
        default=None,
        help="folder of the project's scenario files (default: ./scenarios)",
    )
    calibrate.add_argument(
        "--force", action="store_true", help="write into DIR even if another command made it"
    )
    calibrate.add_argument("--quiet", action="store_true", help="no progress bar")
    calibrate.set_defaults(handler=_command_calibrate)


def _add_batch_parser(commands: argparse._SubParsersAction) -> None:
    batch = commands.add_parser(
        "batch",
        help="run a sweep file's (sample, controller) runs on local processes or a Dask cluster",
        description="Expand a sweep file (a base scenario, grid and random parameters, "
        "controllers, samples) and run every (sample, controller) pair: on a local process "
        "pool by default, or on a running Dask cluster with --scheduler. Each finished run is "
        "saved at once (DIR/runs/<key>.json), so a killed batch loses at most the runs in "
        "flight; --resume continues it. Writes DIR/results.parquet (a row per run), "
        "DIR/summary.csv/.md and figures.",
    )
    batch.add_argument("sweep", help="sweep TOML file, e.g. scenarios/sweeps/cut_in.toml")
    batch.add_argument("--out", metavar="DIR", required=True, help="output folder")
    batch.add_argument(
        "--workers", type=int, default=None, help="local worker processes (default: one per core)"
    )
    batch.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        default=None,
        help="run on a Dask cluster, e.g. tcp://scheduler:8786 (needs "
        "pip install 'acc-sumo[dask]' on every worker)",
    )
    batch.add_argument(
        "--resume", action="store_true", help="skip runs already saved in DIR (any status)"
    )
    batch.add_argument(
        "--retry-failed",
        action="store_true",
        help="with --resume: run failed and timed-out runs again",
    )
    batch.add_argument(
        "--traces",
        action="store_true",
        help="also save every run's trace as DIR/traces/<key>.parquet",
    )
    batch.add_argument(
        "--force",
        action="store_true",
        help="write into DIR even if it holds files acc-sumo did not write there, or another "
        "command's outputs (files of other names are kept; --resume allows it too)",
    )
    batch.add_argument("--quiet", action="store_true", help="no progress bar")
    batch.set_defaults(handler=_command_batch)


def _add_summarize_parser(commands: argparse._SubParsersAction) -> None:
    summarize = commands.add_parser(
        "summarize",
        help="per-controller summary and figures of a batch folder",
        description="Rebuild DIR/results.parquet from the saved runs and write the "
        "per-controller summary (collision rate, percentiles of minimum gap and TTC, comfort, "
        "energy) as DIR/summary.csv/.md with distribution figures.",
    )
    summarize.add_argument("out", metavar="DIR", help="a folder written by acc-sumo batch")
    summarize.set_defaults(handler=_command_summarize)


def _add_controllers_and_sensors(parser: argparse.ArgumentParser) -> None:
    """``--controllers`` (a comma-separated list) and ``--sensors`` of the multi-run commands."""
    parser.add_argument(
        "--controllers",
        default="lqr,constant,dynamic",
        help="comma-separated controllers (default: %(default)s)",
    )
    parser.add_argument(
        "--sensors",
        choices=SENSORS,
        default="fusion",
        help="perception: radar + camera fusion (highway rule unless a scenario's [sensors] "
        "says fusion_rule = 'paper'), or 'ideal' SUMO truth (default: %(default)s)",
    )


def _add_gui_options(parser: argparse.ArgumentParser) -> None:
    """``--gui``, ``--screenshot``, ``--screenshot-at``: watch or record a run in sumo-gui."""
    parser.add_argument(
        "--gui",
        action="store_true",
        help="watch the run in sumo-gui (the ego highlighted and followed, paced to real time; "
        "on a machine without a screen run it under Xvfb, see the README)",
    )
    parser.add_argument(
        "--screenshot", metavar="FILE", help="with --gui: save PNG screenshots (no person needed)"
    )
    parser.add_argument(
        "--screenshot-at",
        type=_times,
        default=None,
        metavar="TIMES",
        help="simulation times of the screenshots, e.g. 5,10 (default: the end of the run)",
    )


def _add_sumo_output_option(parser: argparse.ArgumentParser) -> None:
    """``--sumo-output``: SUMO's own outputs beside the trace."""
    parser.add_argument(
        "--sumo-output",
        type=_sumo_output_list,
        default=(),
        metavar="KINDS",
        help="also write SUMO's own outputs into DIR: a comma-separated list of "
        f"{', '.join(SUMO_OUTPUTS)} (DIR/sumo_<kind>.xml); SUMO's warnings are always "
        "written to DIR/sumo.log and the first few shown",
    )


def _add_safety_options(parser: argparse.ArgumentParser) -> None:
    """``--authority`` and ``--aeb`` (production behaviour; the paper presets have neither)."""
    parser.add_argument(
        "--authority",
        choices=AUTHORITY_PROFILES,
        default=None,
        help="authority between upper and lower controller: 'paper' passes the demand on "
        "(Eq. 20 lives inside the MPC), 'production' applies ISO 15622-style limits and raises "
        "takeover requests (default: the scenario's [safety] table, else 'paper')",
    )
    parser.add_argument(
        "--aeb",
        action="store_true",
        help="add the staged AEB layer (FCW, partial and full braking by time to collision)",
    )


def _add_check_parser(commands: argparse._SubParsersAction) -> None:
    check = commands.add_parser(
        "check",
        help="run the maneuver suite (public protocols) and print a pass/fail table",
        description="Run every maneuver of a suite folder (scenario files with a [criteria] "
        "table: openpilot's longitudinal maneuvers, Euro NCAP car-to-car rear and assisted "
        "driving tests) with each controller on the local process pool, judge each criterion, "
        "print a pass/fail table (a row per maneuver, a column per controller, the failing "
        "criterion and its value in the cell), write DIR/check.md and DIR/check.csv. Exit code "
        "1 if any case fails.",
    )
    check.add_argument(
        "suite",
        nargs="?",
        default="scenarios/maneuvers",
        help="folder of maneuver files (default: %(default)s)",
    )
    _add_controllers_and_sensors(check)
    check.add_argument(
        "--workers", type=_positive_int, default=None, help="worker processes (default: cores)"
    )
    check.add_argument(
        "--out", metavar="DIR", default="results/check", help="output folder (default: %(default)s)"
    )
    _add_safety_options(check)
    check.add_argument("--quiet", action="store_true", help="no progress bar")
    check.add_argument(
        "--force", action="store_true", help="write into a non-empty folder acc-sumo did not make"
    )
    check.set_defaults(handler=_command_check)


def _add_schema_parser(commands: argparse._SubParsersAction) -> None:
    schema = commands.add_parser(
        "schema",
        help="write JSON Schema files for scenario and sweep files (editor validation)",
        description="Write scenario.schema.json and sweep.schema.json: the JSON Schema of the "
        "scenario and sweep TOML files, for editors that validate TOML as it is typed "
        "(e.g. Even Better TOML / taplo, see the README).",
    )
    schema.add_argument(
        "--out", metavar="DIR", default="schemas", help="output folder (default: %(default)s)"
    )
    schema.add_argument(
        "--force", action="store_true", help="write into a non-empty folder acc-sumo did not make"
    )
    schema.set_defaults(handler=_command_schema)


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("acc-sumo")
    except PackageNotFoundError:
        return "unknown (not installed)"


def build_parser() -> argparse.ArgumentParser:
    """The ``acc-sumo`` argument parser (one sub-command per job)."""
    parser = argparse.ArgumentParser(
        prog="acc-sumo",
        description="ACC co-simulation testbench: SUMO traffic, an electric-vehicle plant and "
        "the hierarchical controllers of Wu et al. (MSSP 2024).",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for add in (
        _add_run_parser,
        _add_bench_parser,
        _add_fuzzy_figures_parser,
        _add_fusion_figure_parser,
        _add_compare_parser,
        _add_paper_parser,
        _add_calibrate_parser,
        _add_batch_parser,
        _add_summarize_parser,
        _add_check_parser,
        _add_schema_parser,
    ):
        add(commands)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the process exit code."""
    args = build_parser().parse_args(argv)  # --help ends here, before any heavy import
    from acc_sumo.scenario import ScenarioError
    from acc_sumo.traffic.road import NetworkBuildError

    try:
        return args.handler(args)
    except (ScenarioError, UserInputError, NetworkBuildError) as error:
        print(f"acc-sumo: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
