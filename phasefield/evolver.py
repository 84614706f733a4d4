"""Surface Evolver as an independent model: write a datafile from a template, run /usr/bin/evolver, parse its output.

Surface Evolver (K. Brakke) minimises the energy of a triangulated sharp surface under constraints.  It
shares nothing with phasefield's diffuse-interface model but the physics, so it checks a bridge's force,
Laplace pressure and stability independently of both phasefield and the exact solver
(:mod:`phasefield.exact`).  The validation scripts (``validation/compare_evolver.py``,
``validation/compare_evolver_sweep.py``, ``validation/asymmetric_stability.py``) drive it through this
module in three steps:

1. :func:`bridge_datafile` reads a datafile template -- ``validation/evolver/bridge_eighth.fe`` (one
   mirror-symmetric eighth of a bridge between two equal unit spheres) or ``bridge_quarter.fe`` (a
   quarter, no mid-plane mirror); :func:`template` locates them in the repository -- sets the bridge's
   gap, contact angle and volume, and starts the surface from the cylinder of :func:`cylinder_guess`;
2. :func:`run` writes that datafile and a command file to a temporary folder and runs
   ``evolver -x -f COMMANDS DATAFILE`` (:func:`refinement_commands` writes the refinement part of the
   commands, the templates' ``level`` procedure);
3. :func:`records` reads the lines the commands print (``RESULT level 2 vertices 77 ...``: a tag, then
   name-value pairs) and :func:`negative_eigenvalues` Evolver's own ``eigenprobe`` count.

Evolver is not a dependency of phasefield: :func:`available` says whether it is installed (Debian and
Ubuntu: ``apt-get install -y --no-install-recommends evolver-nox``).  Units are those of the templates:
sphere radius 1, surface tension 1.
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import tempfile
import time
from collections.abc import Iterable, Mapping
from pathlib import Path

#: the Surface Evolver command (Debian's ``evolver-nox`` installs it as /usr/bin/evolver)
EXECUTABLE = "evolver"

#: where the datafile templates lie in a checkout of the repository
TEMPLATES = Path(__file__).resolve().parents[1] / "validation" / "evolver"


def available(executable: str = EXECUTABLE) -> bool:
    """Whether Surface Evolver can be run.

    Parameters
    ----------
    executable : str
        The command to look for on ``PATH`` (or a path to it).

    Returns
    -------
    bool
        True when ``executable`` is found.
    """
    return shutil.which(executable) is not None


def template(name: str) -> Path:
    """The path of a datafile template of the repository (``validation/evolver/<name>``).

    Parameters
    ----------
    name : str
        The template's file name, e.g. ``"bridge_eighth.fe"`` or ``"bridge_quarter.fe"``.

    Returns
    -------
    pathlib.Path
        The template's path.

    Raises
    ------
    FileNotFoundError
        When there is no such file: the templates ship with the repository, not with an installed
        package; pass the path of your own template to :func:`bridge_datafile` instead.
    """
    path = TEMPLATES / name
    if not path.is_file():
        raise FileNotFoundError(
            f"no Surface Evolver template {path} (the templates are in the repository's validation/evolver/)"
        )
    return path


def cylinder_guess(volume: float, gap: float) -> float:
    """Half-filling angle of the cylinder between two equal unit spheres that holds ``volume``.

    The cylinder ``r = sin(beta)`` spans the gap between the spheres' caps; its liquid volume is
    ``pi sin^2(beta) (gap + 2 h) - 2 pi h^2 (3 - h) / 3`` with ``h = 1 - cos(beta)`` (the cylinder between
    the contact planes less the two caps inside it).  It is the starting shape a user would type in,
    with no knowledge of the answer.  Solved by bisection on (0, pi/2) to round-off.

    Parameters
    ----------
    volume : float
        The liquid volume of the whole bridge (sphere radius 1).
    gap : float
        The surface-to-surface distance of the spheres.

    Returns
    -------
    float
        The half-filling angle beta in radians; the cylinder's radius is ``sin(beta)``.
    """

    def vol(b):
        hc = 1.0 - math.cos(b)
        return math.pi * math.sin(b) ** 2 * (gap + 2 * hc) - 2 * math.pi * hc * hc * (3.0 - hc) / 3.0

    lo, hi = 1e-6, 0.5 * math.pi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if vol(mid) < volume else (lo, mid)
    return 0.5 * (lo + hi)


def set_parameters(text: str, params: Mapping[str, float]) -> str:
    """A datafile's text with its ``parameter NAME = ...`` lines set to the given values.

    Parameters
    ----------
    text : str
        The datafile (template) text.
    params : mapping of str to float
        The new value of each parameter, written as ``repr(value)``.

    Returns
    -------
    str
        The text with each named parameter's line replaced.

    Raises
    ------
    ValueError
        When a name does not stand in exactly one ``parameter`` line.
    """
    for name, value in params.items():
        text, n = re.subn(rf"^parameter {re.escape(name)} = .*$", f"parameter {name} = {value!r}", text, flags=re.M)
        if n != 1:
            raise ValueError(f"the datafile has {n} lines 'parameter {name} = ...', not one")
    return text


def bridge_datafile(template_path: str | Path, contact_angle: float, volume: float, gap: float) -> str:
    """A two-sphere bridge's datafile: the template's text with the bridge's parameters set.

    The template (see :func:`template`) takes ``gap``, ``theta`` (degrees), ``vol`` (the whole bridge's
    volume), and the initial neck and contact-line radii ``r0`` and ``rc``; both radii are set to that
    of the cylinder of :func:`cylinder_guess`, the surface Evolver starts from.

    Parameters
    ----------
    template_path : str or pathlib.Path
        The datafile template.
    contact_angle : float
        The contact angle in degrees.
    volume : float
        The liquid volume of the whole bridge.
    gap : float
        The surface-to-surface distance of the spheres.

    Returns
    -------
    str
        The datafile's text.
    """
    rc = math.sin(cylinder_guess(volume, gap))
    return set_parameters(
        Path(template_path).read_text(), {"gap": gap, "theta": contact_angle, "vol": volume, "r0": rc, "rc": rc}
    )


def refinement_commands(levels: int, after: Iterable[str] = ()) -> list[str]:
    """Evolver commands that refine the surface ``levels`` times with the templates' ``level`` procedure.

    Each refinement sets the templates' ``lev`` variable to its number (1, 2, ...), runs ``level``
    (refine, relax, finish with Hessian steps) and then the commands of ``after``.

    Parameters
    ----------
    levels : int
        The number of refinements.
    after : iterable of str
        Commands run after every refinement (e.g. ``["report"]``).

    Returns
    -------
    list of str
        The commands, one a line.
    """
    after = list(after)
    commands = []
    for k in range(1, levels + 1):
        commands += [f"lev := {k}", "level", *after]
    return commands


def run(
    datafile: str, commands: str | Iterable[str], *, timeout: float = 600.0, executable: str = EXECUTABLE
) -> tuple[str | None, float]:
    """Run Surface Evolver on a datafile with a command file, in a temporary folder.

    Runs ``executable -x -f COMMANDS DATAFILE`` (``-x``: exit on error rather than wait for input).

    Parameters
    ----------
    datafile : str
        The datafile's text (e.g. from :func:`bridge_datafile`).
    commands : str or iterable of str
        The command file's text, or its commands one a line.  End them with ``q``.
    timeout : float
        Seconds after which the process is killed.
    executable : str
        The Evolver command.

    Returns
    -------
    stdout : str or None
        What Evolver printed, or None where it ran past ``timeout``.
    wall : float
        The wall time of the process in seconds, start-up included.
    """
    text = commands if isinstance(commands, str) else "\n".join(commands) + "\n"
    with tempfile.TemporaryDirectory() as tmp:
        fe, cmd = Path(tmp) / "bridge.fe", Path(tmp) / "commands.txt"
        fe.write_text(datafile)
        cmd.write_text(text)
        t0 = time.perf_counter()
        try:
            out = subprocess.run(
                [executable, "-x", "-f", str(cmd), str(fe)], capture_output=True, text=True, timeout=timeout
            ).stdout
        except subprocess.TimeoutExpired:
            out = None
        return out, time.perf_counter() - t0


def records(output: str | None, tag: str) -> list[dict[str, float]]:
    """The lines ``TAG name value name value ...`` of Evolver's output, as dicts.

    The templates' ``report`` procedure and the validation scripts' commands print their results so
    (``printf "RESULT level %d vertices %d ..."``): a tag at the start of a line, then name-value pairs.

    Parameters
    ----------
    output : str or None
        Evolver's stdout (None: no output, as :func:`run` returns on a timeout).
    tag : str
        The first word of the lines wanted, e.g. ``"RESULT"``.

    Returns
    -------
    list of dict
        One dict a line, in order, mapping each name to its value as a float; empty where there is no
        such line.
    """
    rows = []
    for m in re.finditer(rf"^{re.escape(tag)} (.*)$", output or "", flags=re.M):
        words = m[1].split()
        rows.append({words[i]: float(words[i + 1]) for i in range(0, len(words) - 1, 2)})
    return rows


def negative_eigenvalues(output: str | None) -> int | None:
    """The number of negative eigenvalues of the Hessian that Evolver's ``eigenprobe 0`` reported.

    ``eigenprobe 0`` prints ``Eigencounts:  N <,  M ==,  K >``: the eigenvalues of the Hessian of the
    energy (on the constraints) below, at and above 0.  A relaxed surface with N > 0 is a saddle,
    unstable; the first such count reported is returned.

    Parameters
    ----------
    output : str or None
        Evolver's stdout.

    Returns
    -------
    int or None
        N, or None where there is no count or Evolver reported an error.
    """
    if not output or "ERROR" in output:
        return None
    m = re.search(r"Eigencounts:\s+(\d+)\s*<", output)
    return int(m[1]) if m else None
