"""``dermis demo``: the main job (kit, renders, accuracy report), with progress bars."""

from __future__ import annotations

import time

import click

from dermis.cli.progress import job_progress


@click.command("demo")
@click.option(
    "-o",
    "--out",
    "out_dir",
    default="out",
    show_default=True,
    type=click.Path(file_okay=False),
    help="Output folder: report.html, images/ and kit/.",
)
@click.option("--profile", default="dEon2007", show_default=True, help="Registered profile name or profile file.")
@click.option("--quick", is_flag=True, help="Small sizes (seconds instead of minutes): the same report, coarser.")
def command(out_dir: str, profile: str, quick: bool) -> None:
    """Bake the skin kit, render the comparisons and write an accuracy report (out/report.html)."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TaskID, TextColumn, TimeElapsedColumn

    from dermis.report import DemoSettings, run_demo
    from dermis.report.demo import prepare_output

    settings = DemoSettings.quick(profile) if quick else DemoSettings.full(profile)
    prepare_output(out_dir, settings)  # bad input fails here, before any progress bar is drawn
    console = Console(stderr=True)
    start = time.perf_counter()
    if not console.is_terminal:  # a log or a CI job: one plain line per step, no bars
        with job_progress("demo", long=True) as update:
            run = run_demo(out_dir, settings, update)
        _summary(run, start)
        return
    with Progress(
        TextColumn("{task.description:<40}"),
        BarColumn(),
        TextColumn("{task.percentage:>5.0f}%"),
        TimeElapsedColumn(),
        console=console,
        transient=False,
    ) as bars:
        tasks: dict[str, TaskID] = {}

        def progress(step: str, done: float, total: float) -> None:
            name = step.split(":")[0]
            if name not in tasks:
                tasks[name] = bars.add_task(name, total=max(total, 1))
            bars.update(tasks[name], completed=done, total=max(total, 1), description=step[:40])

        run = run_demo(out_dir, settings, progress)
    _summary(run, start)


def _summary(run, start: float) -> None:
    click.echo(f"dermis demo finished in {time.perf_counter() - start:.1f} s")
    for line in run.summary:
        click.echo(f"  {line}")
