"""Components of a loop with two coaxial joints, from those of the merged loop.

`loopmodes.model.coaxial` merges coaxial joints k and k + 1 into one joint of angle
``theta' = theta_k + sigma theta_{k+1}``. A prime P' of the merged loop's ring (joints
1..n-1, the merged one k) gives the prime of the loop's ring by the ring map

    c'_k -> c_k c_{k+1} - sigma s_k s_{k+1},   s'_k -> s_k c_{k+1} + sigma c_k s_{k+1},
    c'_j, s'_j -> c_j, s_j (j < k),   c'_j, s'_j -> c_{j+1}, s_{j+1} (j > k),

together with the circle equations of joints k and k + 1. Modulo the circles the map is an
isomorphism of the merged torus times a circle onto the torus, so the image of a prime is
prime, one dimension higher (the circle is absolutely irreducible). Singular applies the
map; both rings must be over the same field (the same w).
"""

from __future__ import annotations

from loopmodes.algebra.ring import Ring
from loopmodes.algebra.singular import SingularFailed, run_singular


def unmerged_generators(
    primes, merged: Ring, ring: Ring, joint: int, sign: int, *, timeout: float, cancel=None
) -> list[tuple[str, ...]]:
    """Generators over ``ring`` of the images of the merged loop's primes.

    Parameters
    ----------
    primes : sequence of sequence of str
        Generators of each prime over ``merged``.
    merged, ring : Ring
        The merged loop's ring (n - 1 revolute joints) and the loop's (n joints).
    joint : int
        k: the merged joint.
    sign : int
        sigma = +1 or -1.
    timeout : float
        Seconds for Singular.

    Returns
    -------
    list of tuple of str
        One generator tuple per prime, circle equations of joints k and k + 1 included.

    Raises
    ------
    ValueError
        If the two rings are not over the same field.
    SingularError
    """
    if (merged.minpoly, merged.parameter_value) != (ring.minpoly, ring.parameter_value):
        raise ValueError("the merged loop's field differs from the loop's")
    k = joint
    images = _unmerging_map(len(ring.variables) // 2, k, sign)
    lines = [merged.declaration("M"), ring.declaration("R"), "short=0;", "setring M;"]
    for index, generators in enumerate(primes):
        lines.append(f"ideal P{index}=" + ",".join(generators) + ";")
    lines += ["setring R;", "map f=M," + ",".join(images) + ";", "int i; ideal Q;"]
    circles = f"c{k}^2+s{k}^2-1,c{k + 1}^2+s{k + 1}^2-1"
    for index in range(len(primes)):
        lines += [
            f"Q=f(P{index}),{circles};",
            f'print("@@P {index}");',
            'for (i=1; i<=ncols(Q); i++) { if (Q[i]!=0) { print("@@G "+string(Q[i])); } }',
        ]
    lines.append('print("@@END");')
    output = run_singular("\n".join(lines), timeout=timeout, cancel=cancel).output
    return _read_unmerged(output, len(primes))


def _unmerging_map(n: int, k: int, sign: int) -> list[str]:
    """Images in the loop's ring (n joints) of the merged ring's variables c'_j, s'_j,
    j = 1..n-1, joint k merged (see the module docstring)."""
    images = []
    for j in range(1, n):
        if j < k:
            images += [f"c{j}", f"s{j}"]
        elif j == k:
            op = "-" if sign > 0 else "+"
            back = "+" if sign > 0 else "-"
            images += [f"c{k}*c{k + 1}{op}s{k}*s{k + 1}", f"s{k}*c{k + 1}{back}c{k}*s{k + 1}"]
        else:
            images += [f"c{j + 1}", f"s{j + 1}"]
    return images


def _read_unmerged(output: str, count: int) -> list[tuple[str, ...]]:
    """The generators of each image prime from the script's output (``@@P``, ``@@G``
    lines, ``@@END``).

    Raises
    ------
    SingularFailed
        If the output ends early or has another number of primes than ``count``.
    """
    out: list[list[str]] = []
    done = False
    for line in (s.strip() for s in output.splitlines()):
        if line.startswith("@@P "):
            out.append([])
        elif line.startswith("@@G ") and out:
            out[-1].append(line[4:])
        elif line == "@@END":
            done = True
    if not done or len(out) != count:
        raise SingularFailed("incomplete Singular output (unmerged primes)", output=output)
    return [tuple(g) for g in out]
