"""Regenerate every figure of the paper from the code (``beachsim paper-figures``).

Each figure is computed, not copied: the deterministic ones (Fig. 1, 2a, 3,
5) by :mod:`beachsim.plots.paper_flows` from :mod:`beachsim.box.flows` and
:mod:`beachsim.box.analysis`; the PDE comparison (Fig. 2b, 2c) by
:mod:`beachsim.pde.compare`; the multi-body ones (Fig. 6, 7, 8) by the
figure functions of the multi-body process. A figure whose module is not
installed is reported as skipped, one that raises as failed; the others are
still written. File names hold the parameters (friction law, fixed point,
coefficients, abrader sizes) so figures from different settings never
overwrite each other.
"""
from __future__ import annotations
from beachsim.config.options import PAPER_FIXED_POINT

import importlib
import os
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

from matplotlib.figure import Figure

#: the point the paper puts the self-dual fixed point at (Fig. 5, 7, 8)
TARGET = PAPER_FIXED_POINT


@dataclass
class FigureResult:
    """Outcome of one figure: ``status`` is "ok", "skipped" (module missing) or "failed"."""

    name: str
    status: str
    path: Path | None = None
    note: str = ""
    seconds: float = 0.0


def _fmt(v: float) -> str:
    return f"{v:.4g}"


def _fp_tag(law: str) -> str:
    from beachsim.box.flows import critical_friction

    nu_s, nu_r = critical_friction(*TARGET, law=law)
    return f"{law}_fp{_fmt(TARGET[0])}-{_fmt(TARGET[1])}_nus{_fmt(nu_s)}_nur{_fmt(nu_r)}"


# ------------------------------------------------------------------ the deterministic figures
def _fig1(quick: bool):
    from beachsim.plots.paper_flows import fig1_component_flows
    return [("fig1_component_flows", fig1_component_flows())]


def _fig2a(quick: bool):
    from beachsim.plots.paper_flows import PAPER_STEADY_STATE, fig2a_steady_state
    tag = "_".join(f"{k.replace('_', '')}-y{_fmt(y[0])}-{_fmt(y[1])}-r{_fmt(z[2])}mm"
                   for k, (y, z) in PAPER_STEADY_STATE.items())
    return [(f"fig2a_steady_state_{tag}", fig2a_steady_state())]


def _fig3(quick: bool):
    from beachsim.plots.paper_flows import fig3_bracketing
    return [("fig3_bracketing_friction10", fig3_bracketing("friction10"))]


def _fig5(law: str, panel: str):
    def make(quick: bool):
        from beachsim.plots.paper_flows import fig5_friction
        return [(f"fig{panel}_self_dual_{_fp_tag(law)}", fig5_friction(law, TARGET))]
    return make


# ------------------------------------------------------------------ figures of other modules
def _optional(module: str, names: Iterable[str]) -> Callable:
    """The first of ``names`` found in ``module``; ImportError when there is none."""
    mod = importlib.import_module(module)
    for n in names:
        f = getattr(mod, n, None)
        if callable(f):
            return f
    raise ImportError(f"{module} has none of {list(names)}")


def _fig2bc(quick: bool):
    import inspect

    f = _optional("beachsim.pde.compare", ("figure_2bc",))
    fig = f(quick=quick) if _accepts(f, "quick") else f()
    deg = inspect.signature(f).parameters.get("degree")
    res = f"_L{deg.default}" if deg is not None and deg.default is not inspect.Parameter.empty else ""
    return [(f"fig2bc_pde_vs_box{res}_typeI-y0.278-0.329-r0.5mm_typeII-y0.83-0.91-r0.1mm", fig)]


def _markov(panel: str, names: tuple[str, ...], tag: str):
    def make(quick: bool):
        f = _optional("beachsim.plots.multibody", names)
        fig = f(quick=quick) if _accepts(f, "quick") else f()
        return [(f"fig{panel}_{tag() if callable(tag) else tag}", fig)]
    return make


def _accepts(f: Callable, name: str) -> bool:
    import inspect
    try:
        return name in inspect.signature(f).parameters
    except (TypeError, ValueError):
        return False


#: figure name -> (what it shows, factory(quick) -> [(file stem, Figure)])
FIGURES: dict[str, tuple[str, Callable]] = {
    "fig1": ("component flows (Eikonal, mean curvature, Gaussian)", _fig1),
    "fig2a": ("steady-state Type I and Type II trajectories, loitering points", _fig2a),
    "fig2bc": ("Bloore's PDE against the steady-state box flow (Type I, Type II)", _fig2bc),
    "fig3": ("bracketing conditions (collisional; self-dual with friction)", _fig3),
    "fig5a": ("self-dual flow with friction10: stable attractor at (0.5, 0.8)", _fig5("friction10", "5a")),
    "fig5b": ("self-dual flow with friction_multi: saddle at (0.5, 0.8)", _fig5("friction_multi", "5b")),
    "fig6a": ("4-body steady-state U-turn", _markov("6a", ("fig6a_uturn",), "4body_uturn")),
    "fig6b": ("9-body self-dual collisional run", _markov("6b", ("fig6b_nine_body",), "9body_self_dual")),
    "fig7": ("splitting of two almost identical pebbles (N = 2)",
             _markov("7", ("fig7_splitting",), lambda: f"splitting_{_fp_tag('friction10')}")),
    "fig8": ("segregation: convergence against sigma", _markov("8", ("fig8_sigma_sweep",),
                                                               lambda: f"sigma_sweep_{_fp_tag('friction10')}")),
}


def generate(out_dir: str | os.PathLike = "outputs/figures", *, only: Iterable[str] | None = None,
             quick: bool = False, dpi: int = 110, log: Callable[[FigureResult], None] | None = None) -> list[FigureResult]:
    """Compute and write the paper's figures as PNGs into ``out_dir``.

    Parameters
    ----------
    out_dir : path
        Created if missing.
    only : iterable of str, optional
        Names from :data:`FIGURES` (default: all).
    quick : bool
        Passed to the figure functions that accept it (smaller multi-body runs).
    log : callable, optional
        Receives each :class:`FigureResult` as soon as its figure is done.

    Returns
    -------
    list of FigureResult
        One per figure file (or per skipped/failed figure).

    Raises
    ------
    ValueError
        If ``only`` names an unknown figure.
    """
    names = list(FIGURES) if only is None else list(only)
    unknown = [n for n in names if n not in FIGURES]
    if unknown:
        raise ValueError(f"unknown figure name(s) {unknown}; allowed: {', '.join(FIGURES)}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    results: list[FigureResult] = []
    for name in names:
        what, make = FIGURES[name]
        t0 = time.monotonic()
        n_before = len(results)
        try:
            made = make(quick)
        except ImportError as e:
            results.append(FigureResult(name, "skipped", note=f"{what}: not available ({e})"))
        except Exception as e:  # noqa: BLE001 - one failing figure must not stop the others
            results.append(FigureResult(name, "failed", note=f"{what}: {type(e).__name__}: {e}"))
        else:
            for stem, fig in made:
                if not isinstance(fig, Figure):
                    results.append(FigureResult(name, "failed", note=f"{what}: the figure function returned "
                                                                     f"{type(fig).__name__}, not a Figure"))
                    continue
                p = out / f"{stem}.png"
                fig.savefig(p, dpi=dpi)
                _close(fig)
                results.append(FigureResult(name, "ok", p, what, time.monotonic() - t0))
        if log is not None:
            for r in results[n_before:]:
                log(r)
    return results


def _close(fig: Figure) -> None:
    # figures made with pyplot by other modules stay registered until closed
    import matplotlib.pyplot as plt
    plt.close(fig)
