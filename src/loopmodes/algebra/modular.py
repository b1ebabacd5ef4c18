"""The modular outline: minimal primes over a large prime field, and their lift to Q.

When the decomposition over Q (or the number field) takes too long, the same
decomposition modulo a large prime p gives, in seconds, the number of components, their
dimensions and their degrees. These hold for every prime except finitely many unlucky
ones (a component over Q can split further modulo p, e.g. a Q-irreducible point set of
degree 16 into points of degrees 1, 1, 1, 2, 11; two components can meet or merge only
modulo a prime dividing some resultant), so the outline is reported as *modular (not
certified)*.

Choice of p. Singular factors over F_p only below 2^29, so p is the largest prime below
2^29 that suits the ring. Over Q(w), p is chosen so that the minimal polynomial of w has
a simple root r modulo p: w -> r maps Z[w] onto F_p (reduction at a prime ideal of degree
1 of the number field), so the decomposition runs over the prime field itself, as fast as
a rational one, and describes the components over Q(w) (not those of the norm over Q).
A p for which the minimal polynomial stays irreducible would give the same information
over the extension field GF(p^k), which Singular handles far more slowly (measured: a
6R loop over Q(sqrt 2) modulo 32003, a non-residue, did not finish in 120 s).

Lift. Each generator of a modular prime (a reduced Gröbner basis, made monic) is lifted
coefficient by coefficient by rational reconstruction. One prime near 2^29 reconstructs
fractions of height up to about 16,000; larger coefficients (a line-symmetric Bricard
mode has some near 2 10^6) take the images of the same prime at further primes
(`lift_components`): the components are matched by dimension, degree and the supports of
their generators (ties broken by the coefficients that are small rationals at each
prime), their coefficients combined by the Chinese remainder theorem, and reconstructed
modulo the product. A lift is kept only if Singular confirms, exactly over Q, that it
contains the loop ideal and has the modular dimension (one prime often reconstructs a
small fraction that is not the coefficient: the check rejects it and more primes are
taken). Its primality and the completeness of the list stay unproven.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import flint
import sympy as sp

from loopmodes.algebra.decompose import Component, minimal_primes
from loopmodes.algebra.ring import Ideal, Ring
from loopmodes.algebra.singular import SingularError, SingularTimeout, run_singular
from loopmodes.algebra.terms import polynomial_terms, substitute, terms_text
from loopmodes.limits import Deadline

LARGEST_PRIME = 536870909
"""The largest prime below 2^29, Singular's limit for factoring over F_p."""


@dataclass(frozen=True)
class ModularOutline:
    """Minimal primes of an ideal modulo a prime.

    Attributes
    ----------
    prime : int
    root : int or None
        The root of the minimal polynomial of w modulo ``prime`` used for w (None over Q).
    components : tuple of Component
        Over ``GF(prime)`` (`loopmodes.algebra.decompose.Component`, with degrees).
    """

    prime: int
    root: int | None
    components: tuple[Component, ...]


def modular_prime(ring: Ring, *, below: int = LARGEST_PRIME + 1) -> tuple[int, int | None]:
    """The largest prime below ``below`` suited to the ring, and the root it uses for w.

    Over Q: the largest prime. Over Q(w): the largest prime p not dividing the leading
    coefficient nor the discriminant of the minimal polynomial, modulo which it has a
    root (a simple one, as the discriminant is nonzero mod p).
    """
    p = sp.prevprime(below)
    if ring.is_rational:
        return int(p), None
    terms = polynomial_terms(ring.minpoly, [ring.parameter])
    degree = max(m[0] for m in terms)
    coefficients = [int(terms.get((k,), 0)) for k in range(degree + 1)]  # low -> high
    poly = sp.Poly(list(reversed(coefficients)), sp.Symbol("x"))
    discriminant = int(sp.discriminant(poly)) if degree > 1 else 1
    for _ in range(10_000):
        if coefficients[-1] % p and discriminant % p:
            roots = flint.nmod_poly(coefficients, int(p)).roots()
            simple = sorted(int(r) for r, multiplicity in roots if multiplicity == 1)
            if simple:
                return int(p), simple[0]
        p = sp.prevprime(p)
    raise ValueError(f"no prime below {below} at which {ring.minpoly} has a root")


def reduce_ideal(ideal: Ideal, prime: int, root: int | None) -> Ideal:
    """The ideal over GF(prime), with w replaced by ``root`` (see the module docstring)."""
    ring = ideal.ring
    if ring.is_rational:
        names = list(ring.variables)
        polynomials = [polynomial_terms(g, names) for g in ideal.generators]
    else:
        names = [*ring.variables, ring.parameter]
        polynomials = [
            substitute(polynomial_terms(g, names), names, {ring.parameter: Fraction(root)})
            for g in ideal.generators
        ]
    width = len(ring.variables)
    generators = []
    for terms in polynomials:
        reduced = {m[:width]: c for m, c in terms.items() if int(c) % prime}
        if any(c.denominator % prime == 0 for c in terms.values()):
            raise ValueError(f"the prime {prime} divides a denominator of the ideal")
        text = terms_text(reduced, ring.variables)
        if text != "0":
            generators.append(text)
    modular = Ring(variables=ring.variables, characteristic=prime)
    return Ideal(ring=modular, generators=tuple(generators) or ("0",))


def modular_primes(
    ideal: Ideal, *, timeout: float, prime: int | None = None, binary=None, cancel=None
) -> ModularOutline:
    """Minimal primes of the ideal modulo a large prime (Singular's minAssGTZ over F_p).

    Parameters
    ----------
    ideal : Ideal
        Over Q or Q(w), integer coefficients.
    timeout : float
        Seconds.
    prime : int, optional
        The prime (default `modular_prime`); over Q(w) it must suit the minimal polynomial.
    cancel : threading.Event, optional
        Stops Singular when set.

    Raises
    ------
    SingularNotFound, SingularTimeout, SingularFailed, SingularCancelled
    """
    p, root = modular_prime(ideal.ring) if prime is None else (prime, None)
    if prime is not None and not ideal.ring.is_rational:
        p, root = modular_prime(ideal.ring, below=prime + 1)
    reduced = reduce_ideal(ideal, p, root)
    components = minimal_primes(reduced, timeout=timeout, binary=binary, cancel=cancel)
    return ModularOutline(prime=p, root=root, components=components)


def rational_reconstruction(a: int, m: int) -> Fraction | None:
    """The fraction n/d with |n|, d <= sqrt(m/2) and n = a d mod m, if there is one."""
    a %= m
    bound = int((m // 2) ** 0.5)
    r0, r1, t0, t1 = m, a, 0, 1
    while r1 > bound:
        q = r0 // r1
        r0, r1 = r1, r0 - q * r1
        t0, t1 = t1, t0 - q * t1
    if t1 == 0 or abs(t1) > bound:
        return None
    value = Fraction(r1, t1)
    if (value.numerator - a * value.denominator) % m:
        return None
    return value


def lift_generators(component: Component, ring: Ring) -> tuple[str, ...] | None:
    """Generators over Q of a prime known modulo p, by rational reconstruction.

    Parameters
    ----------
    component : Component
        Over GF(p) (its ring's characteristic).
    ring : Ring
        The rational ring to lift into (same variables).

    Returns
    -------
    tuple of str or None
        None if a coefficient has no small rational preimage.
    """
    image = monic_image(component)
    return reconstruct([image], ring)


Image = tuple[int, tuple[dict[tuple[int, ...], int], ...]]
"""A prime known modulo p: (p, its generators made monic, as exponent -> residue maps,
sorted by their supports)."""

SMALL = 256
"""Height of a rational coefficient that counts as small when matching components."""
MAX_PRIMES = 8
"""Primes combined at most to lift one outline."""


def _leading(monomial: tuple[int, ...]) -> tuple:
    return (sum(monomial), tuple(-e for e in monomial)[::-1])


def monic_image(component: Component) -> Image:
    """The component's generators modulo p, each divided by its leading coefficient
    (degree first), sorted by their supports (the same order at every lucky prime)."""
    p = component.ring.characteristic
    names = component.ring.variables
    generators = []
    for text in component.generators:
        terms = polynomial_terms(text, names)
        residues = {m: c.numerator * pow(c.denominator, -1, p) % p for m, c in terms.items()}
        residues = {m: r for m, r in residues.items() if r}
        inverse = pow(residues[max(residues, key=_leading)], -1, p)
        generators.append({m: r * inverse % p for m, r in residues.items()})
    generators.sort(key=lambda g: sorted(g, key=_leading, reverse=True))
    return p, tuple(generators)


def _shape(image: Image) -> tuple:
    return tuple(tuple(sorted(g)) for g in image[1])


def _small(residue: int, p: int) -> Fraction | None:
    value = rational_reconstruction(residue, p)
    if value is None or max(abs(value.numerator), value.denominator) > SMALL:
        return None
    return value


def _agree(first: Image, second: Image) -> bool:
    """No coefficient that is a small rational at both primes differs."""
    for g, h in zip(first[1], second[1], strict=True):
        for m, r in g.items():
            a, b = _small(r, first[0]), _small(h[m], second[0])
            if a is not None and b is not None and a != b:
                return False
    return True


def reconstruct(images, ring: Ring) -> tuple[str, ...] | None:
    """Generators over Q from the images of one prime at several primes (Chinese
    remainder theorem, then rational reconstruction modulo the product).

    Parameters
    ----------
    images : sequence of Image
        Of one component, with the same shape (`monic_image`).
    ring : Ring
        The rational ring (same variables).

    Returns
    -------
    tuple of str or None
        None if some coefficient has no rational preimage of small enough height.
    """
    modulus = math.prod(p for p, _ in images)
    out = []
    for k, reference in enumerate(images[0][1]):
        lifted = {}
        for monomial in reference:
            value, combined = 0, 1
            for p, generators in images:
                residue = generators[k][monomial]
                step = (residue - value) * pow(combined, -1, p) % p
                value, combined = value + combined * step, combined * p
            fraction = rational_reconstruction(value, modulus)
            if fraction is None:
                return None
            lifted[monomial] = fraction
        out.append(terms_text(lifted, ring.variables))
    return tuple(out)


@dataclass(frozen=True)
class Lifted:
    """Lifts of the components of a modular outline, each checked over Q.

    Attributes
    ----------
    generators : tuple of (tuple of str or None)
        Per component of the outline: generators over Q that Singular confirmed (they
        contain the ideal and have the modular dimension), or None.
    primes : tuple of int
        The primes whose images were used (the outline's first).
    notes : tuple of str
    """

    generators: tuple[tuple[str, ...] | None, ...]
    primes: tuple[int, ...]
    notes: tuple[str, ...]


def lift_components(
    ideal: Ideal,
    outline: ModularOutline,
    *,
    deadline: Deadline,
    max_primes: int = MAX_PRIMES,
    binary=None,
    cancel=None,
) -> Lifted:
    """Lift every component of a modular outline over Q, with more primes as needed.

    Each component is reconstructed from its images (`reconstruct`) and the candidate is
    checked exactly over Q (`check_lifts`): a single prime often gives a small fraction
    that is not the coefficient, and the check rejects it. The components not lifted yet
    are computed again modulo the next primes below the outline's (`modular_primes`),
    matched (see the module docstring) and reconstructed from all their images; a prime
    at which a component has no unique match (unlucky: it splits, or two components look
    alike) is skipped for it. Stops when every component is lifted, after ``max_primes``
    primes, or at the deadline (keeping what is lifted).

    Parameters
    ----------
    ideal : Ideal
        Over Q.
    outline : ModularOutline
        Its outline at a first prime.
    deadline : Deadline
        For the further modular decompositions and the checks.
    cancel : threading.Event, optional
        Stops Singular when set.

    Returns
    -------
    Lifted
    """
    count = len(outline.components)
    if not ideal.ring.is_rational:
        return Lifted((None,) * count, (outline.prime,), ())
    lifting = _Lifting(ideal, outline, deadline, binary, cancel)
    primes, notes, p = [outline.prime], [], outline.prime
    try:
        lifting.check(range(count))
        while any(g is None for g in lifting.lifts) and len(primes) < max_primes:
            seconds = deadline.remaining()
            if seconds < 0.5:
                notes.append("lifting stopped by the time limit")
                break
            p = int(sp.prevprime(p))
            try:
                further = modular_primes(ideal, timeout=seconds, prime=p, binary=binary,
                                         cancel=cancel)  # fmt: skip
            except SingularTimeout:
                notes.append(f"lifting stopped by the time limit (modulo {p})")
                break
            primes.append(p)
            lifting.check(lifting.add_images(further))
    except (SingularError, ValueError) as exc:
        notes.append(f"lifting stopped: {exc}")
    done = sum(g is not None for g in lifting.lifts)
    notes.insert(0, f"{done} of {count} component(s) lifted to Q with {len(primes)} prime(s)")
    return Lifted(tuple(lifting.lifts), tuple(primes), tuple(notes))


class _Lifting:
    """The lift of a modular outline's components in progress (`lift_components`).

    Attributes
    ----------
    images : list of list of Image
        Per component: its images at the primes used so far, the outline's first.
    tried : list of (tuple of str or None)
        Per component: the last candidate lift sent to the exact check.
    lifts : list of (tuple of str or None)
        Per component: the lift confirmed by the check, or None.
    """

    def __init__(self, ideal: Ideal, outline: ModularOutline, deadline: Deadline, binary, cancel):
        self.ideal, self.outline, self.deadline = ideal, outline, deadline
        self.binary, self.cancel = binary, cancel
        count = len(outline.components)
        self.images = [[monic_image(c)] for c in outline.components]
        self.lifts: list[tuple[str, ...] | None] = [None] * count
        self.tried: list[tuple[str, ...] | None] = [None] * count

    def check(self, indices) -> None:
        """Reconstruct the given components from their images and check, exactly over
        Q, those whose candidate is new."""
        candidates = {}
        for k in indices:
            candidate = reconstruct(self.images[k], self.ideal.ring)
            if candidate is not None and candidate != self.tried[k]:
                candidates[k] = self.tried[k] = candidate
        if not candidates:
            return
        todo = [(g, self.outline.components[k].dimension) for k, g in candidates.items()]
        answers = check_lifts(self.ideal, todo, timeout=max(self.deadline.remaining(), 0.1),
                              binary=self.binary, cancel=self.cancel)  # fmt: skip
        for k, ok in zip(candidates, answers, strict=True):
            self.lifts[k] = candidates[k] if ok else None

    def add_images(self, further: ModularOutline) -> list[int]:
        """Add to each component not lifted yet its unique match in the outline at a
        further prime; the indices of the components that got one."""
        candidates = [monic_image(c) for c in further.components]
        grown = []
        for k, c in enumerate(self.outline.components):
            if self.lifts[k] is not None:
                continue
            match = _unique_match(self.images[k][0], c, candidates, further.components)
            if match is not None:
                self.images[k].append(match)
                grown.append(k)
        return grown


def _unique_match(first: Image, component: Component, candidates, components) -> Image | None:
    """The one image among ``candidates`` (those of ``components`` at a further prime)
    with the component's dimension and degree, the shape of its first image ``first``
    and no disagreeing small coefficient; None if there is none or more than one."""
    shape = _shape(first)
    same = [
        i
        for i, d in zip(candidates, components, strict=True)
        if (d.dimension, d.degree) == (component.dimension, component.degree) and _shape(i) == shape
    ]
    same = [i for i in same if _agree(first, i)]
    return same[0] if len(same) == 1 else None


def check_lifts(ideal: Ideal, lifts, *, timeout: float, binary=None, cancel=None) -> list[bool]:
    """For each lifted prime: does it contain the ideal, and is its dimension the given one?

    Parameters
    ----------
    ideal : Ideal
        Over Q.
    lifts : sequence of (tuple of str, int)
        Lifted generators and the modular dimension.

    Returns
    -------
    list of bool
        One per lift, exact over Q.
    """
    lines = [ideal.ring.declaration("R"), "option(redSB);", ideal.singular_definition("I")]
    lines.append("ideal P; ideal N; int ok;")
    for generators, dimension in lifts:
        lines.append("P=std(ideal(" + ",".join(generators) + "));")
        lines.append("N=reduce(I,P); ok=(size(N)==0) && (dim(P)==" + str(dimension) + ");")
        lines.append('print("@@LIFT "+string(ok));')
    run = run_singular("\n".join(lines), timeout=timeout, binary=binary, cancel=cancel)
    answers = [
        line.split()[1] == "1" for line in run.output.splitlines() if line.startswith("@@LIFT")
    ]
    if len(answers) != len(lifts):
        raise ValueError("Singular did not check every lift")
    return answers
