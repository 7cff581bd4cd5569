"""The ten Table I objects of the paper, built in code from documented dimensions.

Each builder returns an :class:`ObjectModel` in its resting pose: lying along x (the axial
direction, whose extent is the Table I axial size), z up, origin at the bounding-box centre.
Dimensions in this file are millimetres and grams; :func:`_build` converts to SI.

How the mass is modelled: every object is a set of non-overlapping watertight solids, each
with the mass its real counterpart plausibly has (a bottle's cap, wall and contents; a
flashlight's batteries and housing; a knife's steel blade and plastic grip). Liquid contents
of a bottle lying on its side fill the body below a horizontal level found from the liquid's
volume, so their mass sits low. The parts' masses add up to the Table I mass exactly; the
centre of mass and inertia come from these solids (``mass_properties``), never from the
collision hulls. The per-object choices and the resulting centre-of-mass offsets are in
docs/design-notes/objects.md.

Collision: exact MuJoCo primitives where the object is a box or cylinders; otherwise each
convex part is its own hull and each non-convex part is split by CoACD (``bayesgrasp.sim.objects.hulls``,
cached on disk).

Why one module of about 630 lines (issue 26): it is the catalogue of the ten objects, one
builder of 30-50 lines each, and the mesh helpers they share; a reader compares the builders
with each other and with Table I's sizes, so they stay side by side.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import manifold3d
import numpy as np
import trimesh

from bayesgrasp.sim.objects.hulls import DEFAULT_PARAMS, CoacdParams, mesh_shapes
from bayesgrasp.sim.objects.materials import rubber_friction
from bayesgrasp.sim.objects.model import CollisionShape, ObjectModel, VisualPart, mass_properties

SECTIONS = 48  # facets around surfaces of revolution (1 mm chord error on a 37 mm radius)
QUAT_Z_TO_X = (float(np.cos(np.pi / 4)), 0.0, float(np.sin(np.pi / 4)), 0.0)  # cylinder axis -> x

# Densities [g/cm^3].
STEEL = 7.85
ALUMINIUM = 2.74  # 2011/6061-type bar stock (the 25 x 25 x 130 mm bar weighs 222.6 g)

Rgba = tuple[float, float, float, float]


# --------------------------------------------------------------------------- geometry helpers
def _to_manifold(mesh: trimesh.Trimesh) -> manifold3d.Manifold:
    m64 = manifold3d.Mesh64(
        vert_properties=np.ascontiguousarray(mesh.vertices, dtype=np.float64),
        tri_verts=np.ascontiguousarray(mesh.faces, dtype=np.uint64),
    )
    return manifold3d.Manifold(m64)


def _from_manifold(man: manifold3d.Manifold) -> trimesh.Trimesh:
    out = man.to_mesh64()
    verts = np.asarray(out.vert_properties, dtype=float)[:, :3]
    return trimesh.Trimesh(verts, np.asarray(out.tri_verts, dtype=np.int64), process=True)


def _union(*meshes: trimesh.Trimesh) -> trimesh.Trimesh:
    man = _to_manifold(meshes[0])
    for m in meshes[1:]:
        man = man + _to_manifold(m)
    return _from_manifold(man)


def _difference(base: trimesh.Trimesh, *cutters: trimesh.Trimesh) -> trimesh.Trimesh:
    man = _to_manifold(base)
    for c in cutters:
        man = man - _to_manifold(c)
    return _from_manifold(man)


def _slab(mesh: trimesh.Trimesh, axis: int, lo: float | None = None, hi: float | None = None) -> trimesh.Trimesh:
    """The part of ``mesh`` with ``lo <= coordinate[axis] <= hi`` (None: unbounded)."""
    man = _to_manifold(mesh)
    e = np.zeros(3)
    e[axis] = 1.0
    if lo is not None:
        man = man.trim_by_plane(tuple(e), float(lo))
    if hi is not None:
        man = man.trim_by_plane(tuple(-e), -float(hi))
    return _from_manifold(man)


def _revolve_x(profile: list[tuple[float, float]], sections: int = SECTIONS) -> trimesh.Trimesh:
    """Solid of revolution about the x axis from (radius, x) points that start and end at r=0."""
    pts = np.asarray(profile, dtype=float)
    mesh = trimesh.creation.revolve(pts, sections=sections)
    mesh.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, (0, 1, 0)))  # z -> x
    if not mesh.is_watertight or mesh.volume <= 0:
        raise RuntimeError("revolved profile is not a closed solid")
    return mesh


def _cyl_x(radius: float, x0: float, x1: float, sections: int = SECTIONS) -> trimesh.Trimesh:
    """Cylinder of ``radius`` along x from ``x0`` to ``x1``."""
    return trimesh.creation.cylinder(radius=radius, segment=[[x0, 0, 0], [x1, 0, 0]], sections=sections)


def _box(lo: tuple[float, float, float], hi: tuple[float, float, float]) -> trimesh.Trimesh:
    lo_, hi_ = np.asarray(lo, float), np.asarray(hi, float)
    return trimesh.creation.box(
        extents=hi_ - lo_, transform=trimesh.transformations.translation_matrix((lo_ + hi_) / 2)
    )


def _prism_z(polygon_xy: list[tuple[float, float]], z0: float, z1: float) -> trimesh.Trimesh:
    """Convex prism: the hull of a convex (x, y) polygon swept from z0 to z1."""
    poly = np.asarray(polygon_xy, dtype=float)
    pts = np.vstack([np.c_[poly, np.full(len(poly), z0)], np.c_[poly, np.full(len(poly), z1)]])
    return trimesh.convex.convex_hull(pts)


def _volume_cm3(mesh: trimesh.Trimesh) -> float:
    return float(mesh.volume) / 1000.0  # mesh in mm


def _fill_level(body: trimesh.Trimesh, volume_cm3: float) -> float:
    """Height z [mm] below which ``body`` holds ``volume_cm3`` (bisection)."""
    if volume_cm3 >= _volume_cm3(body):
        raise ValueError(f"contents of {volume_cm3:.1f} cm^3 do not fit a {_volume_cm3(body):.1f} cm^3 body")
    lo, hi = float(body.bounds[0, 2]), float(body.bounds[1, 2])
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if _volume_cm3(_slab(body, 2, hi=mid)) < volume_cm3:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _liquid_filled(
    body: trimesh.Trimesh, wall_g: float, content_g: float, content_density: float
) -> tuple[list[tuple[trimesh.Trimesh, float]], float]:
    """Split a container body lying on its side into (solid, grams) parts, and the fill level.

    The contents (``content_g`` of density ``content_density`` g/cm^3) occupy the body below
    a horizontal level; the wall mass is spread over the whole body volume (walls are under
    1 mm thick, so their volume is neglected).
    """
    level = _fill_level(body, content_g / content_density)
    lower, upper = _slab(body, 2, hi=level), _slab(body, 2, lo=level)
    v_total = _volume_cm3(body)
    wall_per_cm3 = wall_g / v_total
    return [
        (lower, content_g + wall_per_cm3 * _volume_cm3(lower)),
        (upper, wall_per_cm3 * _volume_cm3(upper)),
    ], level


def _bands_x(mesh: trimesh.Trimesh, cuts: list[float], colours: list[Rgba]) -> list[tuple[trimesh.Trimesh, Rgba]]:
    """Cut ``mesh`` at the x positions ``cuts`` into len(cuts)+1 bands, coloured in order."""
    if len(colours) != len(cuts) + 1:
        raise ValueError("need one colour per band")
    edges: list[float | None] = [None, *cuts, None]
    return [(_slab(mesh, 0, lo=edges[i], hi=edges[i + 1]), colours[i]) for i in range(len(colours))]


# --------------------------------------------------------------------------- assembly
@dataclass(frozen=True)
class _Prim:
    """A MuJoCo primitive in the build frame [mm]; converted to SI by :func:`_build`."""

    kind: str
    size_mm: tuple[float, ...]
    pos_mm: tuple[float, float, float]
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)


def _cyl_prim(radius: float, x0: float, x1: float) -> _Prim:
    return _Prim("cylinder", (radius, (x1 - x0) / 2), ((x0 + x1) / 2, 0.0, 0.0), QUAT_Z_TO_X)


def _box_prim(lo: tuple[float, float, float], hi: tuple[float, float, float]) -> _Prim:
    lo_, hi_ = np.asarray(lo, float), np.asarray(hi, float)
    return _Prim("box", tuple((hi_ - lo_) / 2), tuple((hi_ + lo_) / 2))


@dataclass
class _Design:
    """An object in the build frame: millimetres, grams, x axial, z up."""

    name: str
    object_set: str
    mass_g: float
    solids: list[tuple[trimesh.Trimesh, float]]  # (watertight solid, grams); must not overlap
    visuals: list[tuple[trimesh.Trimesh, Rgba]]
    collision: list[_Prim | trimesh.Trimesh]  # primitives, or meshes (convex -> hull, else CoACD)
    summary: str  # what it is
    pose: str  # how it rests on the table
    material: str = "plastic"  # surface material (sim/objects/materials.py): its friction against the rubber
    notes: list[str] = field(default_factory=list)


def _build(d: _Design, params: CoacdParams = DEFAULT_PARAMS, cache_dir=None) -> ObjectModel:
    parts_g = sum(g for _, g in d.solids)
    if abs(parts_g - d.mass_g) > 1e-6:
        raise RuntimeError(f"{d.name}: parts weigh {parts_g:.3f} g, Table I says {d.mass_g} g")
    lo = np.min([m.bounds[0] for m, _ in d.visuals], axis=0)
    hi = np.max([m.bounds[1] for m, _ in d.visuals], axis=0)
    centre = (lo + hi) / 2

    def to_si(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
        out = mesh.copy()
        out.apply_translation(-centre)
        out.apply_scale(1e-3)
        return out

    mass_kg = d.mass_g / 1000.0
    # density in mass_properties' units is relative: grams per mm^3 works as well as any.
    com, inertia = mass_properties([(to_si(m), g / m.volume) for m, g in d.solids], mass_kg)

    collision: list[CollisionShape] = []
    for item in d.collision:
        if isinstance(item, _Prim):
            pos = (np.asarray(item.pos_mm) - centre) * 1e-3
            collision.append(CollisionShape(item.kind, tuple(s * 1e-3 for s in item.size_mm), tuple(pos), item.quat))
        else:
            collision.extend(mesh_shapes(to_si(item), params, cache_dir))

    c = com * 1e3
    description = (
        f"{d.summary}; {d.pose}; centre of mass ({c[0]:+.1f}, {c[1]:+.1f}, {c[2]:+.1f}) mm from the bounding-box centre"
    )
    extents = (hi - lo) * 1e-3
    return ObjectModel(
        name=d.name,
        object_set=d.object_set,
        mass_kg=mass_kg,
        com_m=com,
        inertia_kgm2=inertia,
        collision=tuple(collision),
        axial_size_m=float(extents[0]),
        visual=tuple(VisualPart(to_si(m), rgba) for m, rgba in d.visuals),
        friction=rubber_friction(d.material),
        material=d.material,
        description=description,
        extents_m=extents,
    )


# --------------------------------------------------------------------------- known objects
def make_screw(params: CoacdParams = DEFAULT_PARAMS, cache_dir=None) -> ObjectModel:
    """M20 x 100 hex bolt, 292.52 g, 112 mm: 30 mm across flats x 13 mm head, threaded end.

    Zinc-plated steel throughout (one density); the head holds about a quarter of the
    volume, so the centre of mass sits 9.4 mm from the middle towards the head (-x).
    Threads (2.5 mm pitch, 1.35 mm deep) are stacked triangular ridges over the last 44 mm.
    """
    head_len, length, af = 13.0, 112.0, 30.0
    r_hex = af / np.sqrt(3.0)  # circumradius; vertices at 0, 60, ... deg: a flat faces -z
    ang = np.deg2rad(np.arange(6) * 60.0)
    hexagon = np.c_[r_hex * np.cos(ang), r_hex * np.sin(ang)]  # (y, z)
    pts = np.vstack([np.c_[np.zeros(6), hexagon], np.c_[np.full(6, head_len), hexagon]])
    head = trimesh.convex.convex_hull(pts)

    r_major, r_minor, pitch, thread_start = 10.0, 8.65, 2.5, 66.0
    profile = [(0.0, head_len), (r_major, head_len), (r_major, thread_start)]
    k = 1
    while thread_start + k * pitch / 2 <= length - 2.25:
        profile.append((r_minor if k % 2 else r_major, thread_start + k * pitch / 2))
        k += 1
    profile += [(8.0, length), (0.0, length)]
    shank = _revolve_x(profile)
    # a facet, not a ridge, faces -z: on a ridge the bolt rocks on its thread tip without settling
    shank.apply_transform(trimesh.transformations.rotation_matrix(np.pi / SECTIONS, (1, 0, 0)))
    plain, threaded = _slab(shank, 0, hi=thread_start), _slab(shank, 0, lo=thread_start)

    vols = [head.volume, plain.volume, threaded.volume]
    grams = [292.52 * v / sum(vols) for v in vols]  # one density: mass in proportion to volume
    return _build(
        _Design(
            name="screw",
            object_set="known",
            mass_g=292.52,
            solids=[(head, grams[0]), (plain, grams[1]), (threaded, grams[2])],
            visuals=[
                (head, (0.55, 0.56, 0.60, 1.0)),
                (plain, (0.72, 0.73, 0.76, 1.0)),
                (threaded, (0.62, 0.63, 0.67, 1.0)),
            ],
            collision=[_union(head, shank)],
            material="steel",
            summary="M20 x 100 steel hex bolt (30 mm AF x 13 mm head at -x, 44 mm thread), uniform steel",
            pose="lies on its side on a flat of the hex head, shank along x",
        ),
        params,
        cache_dir,
    )


def make_yogurt(params: CoacdParams = DEFAULT_PARAMS, cache_dir=None) -> ObjectModel:
    """Drinking-yogurt bottle, 211.72 g, 100 mm long, 60 mm body diameter, cap at +x.

    PET bottle 14 g, PP cap 3 g, 194.72 g of yogurt (1.06 g/cm^3, 184 cm^3) filling the
    body lying on its side up to 15.5 mm above the axis (87 % full): the centre of mass sits
    4.2 mm below the axis and 8.7 mm towards the base.
    """
    body = _revolve_x([(0, 0), (26, 0), (29, 2), (30, 5), (30, 66), (28, 72), (23, 79), (17, 84), (16, 86), (0, 86)])
    cap = _revolve_x([(0, 86), (18.5, 86), (18.5, 99), (17.5, 100), (0, 100)])
    contents, level = _liquid_filled(body, wall_g=14.0, content_g=194.72, content_density=1.06)
    white, pink, cream = (0.96, 0.96, 0.94, 1.0), (0.86, 0.22, 0.45, 1.0), (0.98, 0.92, 0.78, 1.0)
    return _build(
        _Design(
            name="yogurt",
            object_set="known",
            mass_g=211.72,
            solids=[*contents, (cap, 3.0)],
            visuals=[
                *_bands_x(body, [8, 30, 44, 62], [white, pink, cream, pink, white]),
                (cap, (0.95, 0.78, 0.15, 1.0)),
            ],
            collision=[_union(body, cap)],
            summary=f"yogurt bottle 60 x 100 mm, 194.7 g of yogurt filled to {level:+.1f} mm (axis 0)",
            pose="lies on its side, cap at +x",
        ),
        params,
        cache_dir,
    )


def make_tennis_container(params: CoacdParams = DEFAULT_PARAMS, cache_dir=None) -> ObjectModel:
    """Tube of three tennis balls, 221.10 g, 210 mm long, 73 mm diameter, lid at +x.

    Three 57.5 g balls (66.8 mm) rest on the lower wall of the 70 mm bore, so the centre of
    mass is 1.2 mm below the axis; tube 36 g (1.5 mm bottom at -x), lid with metal seal 12.6 g.
    """
    r_tube, r_lid, r_bore, r_ball, bottom = 36.5, 37.5, 35.0, 33.4, 1.5
    tube_outer, lid_outer = _cyl_x(r_tube, 0, 198), _cyl_x(r_lid, 198, 210)
    bore = _cyl_x(r_bore, bottom, 208.5)
    balls = [
        trimesh.creation.icosphere(subdivisions=3, radius=r_ball).apply_translation(
            (bottom + 0.1 + r_ball + 2 * r_ball * i + 0.1 * i, 0, -(r_bore - r_ball) + 0.05)
        )
        for i in range(3)
    ]
    tube, lid = _difference(tube_outer, bore), _difference(lid_outer, bore)
    grey, black, yellow = (0.80, 0.82, 0.85, 1.0), (0.08, 0.08, 0.10, 1.0), (0.84, 0.90, 0.18, 1.0)
    return _build(
        _Design(
            name="tennis_container",
            object_set="known",
            mass_g=221.10,
            solids=[(tube, 36.0), (lid, 12.6), *[(b, 57.5) for b in balls]],
            visuals=[
                *_bands_x(tube_outer, [20, 80, 115, 180], [grey, black, yellow, black, grey]),
                (lid_outer, (0.96, 0.96, 0.96, 1.0)),
            ],
            collision=[_cyl_prim(r_tube, 0, 198), _cyl_prim(r_lid, 198, 210)],
            summary="tennis-ball tube 73 x 210 mm holding three 57.5 g balls resting on the lower wall",
            pose="lies on its side, lid at +x",
        ),
        params,
        cache_dir,
    )


def make_flashlight(params: CoacdParams = DEFAULT_PARAMS, cache_dir=None) -> ObjectModel:
    """2 x AA aluminium flashlight, 76.52 g, 131 mm: 20 mm barrel, 25 mm head at +x.

    The two AA cells (46 g) fill the barrel from the tail cap (-x) to the head, the housing
    weighs 19.5 g (barrel) + 11 g (head, reflector, LED), so the centre of mass sits 3.9 mm
    from the middle towards the battery (tail) end.

    The head is an octagonal anti-roll bezel, 25 mm across flats, lying on a flat (as many
    flashlight heads are made), and the round tail cap is turned so a facet faces the
    table: a round head on a round tail cap balanced on two facet ridges and rocked on
    the table without ever coming to rest (measured: peaks of 0.12 rad/s and 1.4 mm/s,
    for ever); now it lies still (tests/test_objects_settle.py).
    """
    body = _revolve_x([(0, 0), (10.5, 0), (10.5, 8), (10, 8), (10, 100), (12.5, 106), (0, 106)])
    body.apply_transform(trimesh.transformations.rotation_matrix(np.pi / SECTIONS, (1, 0, 0)))  # facet down
    r_oct = 12.5 / np.cos(np.pi / 8)  # circumradius of a 25 mm across-flats octagon
    ang = np.pi / 8 + np.arange(8) * np.pi / 4  # flats face -z, +z, -y, +y
    octagon = np.c_[r_oct * np.cos(ang), r_oct * np.sin(ang)]  # (y, z)
    bezel = trimesh.convex.convex_hull(
        np.vstack([np.c_[np.full(8, 105.0), octagon], np.c_[np.full(8, 131.0), octagon]])
    )
    outer = _difference(_union(body, bezel), _cyl_x(10.5, 130.5, 132.0))  # lens recess at the front
    cells = _cyl_x(7.25, 4.0, 105.0)  # two 50.5 mm AA cells end to end
    housing = _difference(outer, cells)
    barrel, head = _slab(housing, 0, hi=100.0), _slab(housing, 0, lo=100.0)
    black, red = (0.07, 0.07, 0.08, 1.0), (0.62, 0.06, 0.06, 1.0)
    lens = _cyl_x(10.4, 130.4, 130.7)
    return _build(
        _Design(
            name="flashlight",
            object_set="known",
            mass_g=76.52,
            solids=[(cells, 46.0), (barrel, 19.52), (head, 11.0)],
            visuals=[
                *_bands_x(outer, [8, 60, 100], [black, (0.25, 0.25, 0.27, 1.0), red, black]),
                (lens, (0.90, 0.95, 1.00, 1.0)),
            ],
            collision=[outer],
            material="aluminium",  # anodised
            summary=(
                "2xAA flashlight 25 x 131 mm with an octagonal head, 46 g of cells in the barrel towards the tail (-x)"
            ),
            pose="lies on its side on a flat of the head and on the tail cap, head at +x",
        ),
        params,
        cache_dir,
    )


def make_metal_bar(params: CoacdParams = DEFAULT_PARAMS, cache_dir=None) -> ObjectModel:
    """Aluminium square bar 130 x 25 x 25 mm, 222.62 g (2.74 g/cm^3), uniform.

    The paint-marked end (-x, 4 mm, grade colour) is only a colour: the centre of mass is
    at the geometric centre.
    """
    length, side = 130.0, 25.0
    bar = _box((0, -side / 2, -side / 2), (length, side / 2, side / 2))
    return _build(
        _Design(
            name="metal_bar",
            object_set="known",
            mass_g=222.62,
            solids=[(bar, 222.62)],
            visuals=_bands_x(
                bar, [4.0, 129.5], [(0.10, 0.30, 0.75, 1.0), (0.77, 0.78, 0.80, 1.0), (0.88, 0.88, 0.90, 1.0)]
            ),
            collision=[_box_prim((0, -side / 2, -side / 2), (length, side / 2, side / 2))],
            summary=f"aluminium square bar 130 x 25 x 25 mm ({ALUMINIUM} g/cm^3), uniform",
            pose="lies flat on a side face",
            material="aluminium",
        ),
        params,
        cache_dir,
    )


# --------------------------------------------------------------------------- novel objects
def make_lays(params: CoacdParams = DEFAULT_PARAMS, cache_dir=None) -> ObjectModel:
    """Lay's Stax canister, 128.48 g, 210 mm long, 72 mm diameter, lid at +x.

    Paperboard tube 20 g, metal bottom 6 g (-x), plastic lid 5.5 g; 96.98 g of stacked
    crisps as a 58 mm stack filling 170 mm from the bottom and resting on the lower wall:
    the centre of mass sits 14.8 mm towards the bottom and 4.6 mm below the axis.
    """
    r_tube, r_lid, r_bore, bottom = 36.0, 37.5, 35.2, 1.5
    r_stack, stack_len = 29.0, 170.0
    base = _cyl_x(r_tube, 0, bottom)
    tube_outer, lid_outer = _cyl_x(r_tube, bottom, 200), _cyl_x(r_lid, 200, 210)
    bore = _cyl_x(r_bore, bottom, 209)
    tube, lid = _difference(tube_outer, bore), _difference(lid_outer, bore)
    stack = _cyl_x(r_stack, bottom + 0.5, bottom + 0.5 + stack_len).apply_translation((0, 0, -(r_bore - r_stack) + 0.1))
    red, yellow = (0.80, 0.08, 0.10, 1.0), (0.98, 0.78, 0.08, 1.0)
    return _build(
        _Design(
            name="lays",
            object_set="novel",
            mass_g=128.48,
            solids=[(base, 6.0), (tube, 20.0), (lid, 5.5), (stack, 96.98)],
            visuals=[
                (base, (0.70, 0.71, 0.74, 1.0)),
                *_bands_x(tube_outer, [60, 150], [red, yellow, red]),
                (lid_outer, (0.86, 0.86, 0.88, 1.0)),
            ],
            collision=[_cyl_prim(r_tube, 0, 200), _cyl_prim(r_lid, 200, 210)],
            summary="crisps canister 72 x 210 mm, 97 g crisp stack settled at the bottom (-x) and low",
            pose="lies on its side, lid at +x",
            material="paperboard",
        ),
        params,
        cache_dir,
    )


def make_realsense_box(params: CoacdParams = DEFAULT_PARAMS, cache_dir=None) -> ObjectModel:
    """Retail box of a RealSense D435, 130.90 g, 145 x 75 x 55 mm (estimated), lying flat.

    Inside: the 72 g camera (90 x 25 x 25 mm aluminium) on a foam insert towards -x and the
    top, a 25 g coiled USB cable at the +x bottom; box, insert and papers (33.9 g) spread
    uniformly. The centre of mass is within a few mm of the box centre.
    """
    lx, ly, lz = 145.0, 75.0, 55.0
    shell = _box((-lx / 2, -ly / 2, -lz / 2), (lx / 2, ly / 2, lz / 2))
    camera = _box((-65, -12.5, -4.5), (25, 12.5, 20.5))
    cable = _box((22, -25, -25), (62, 25, -5))
    rest = _difference(shell, camera, cable)
    top_z = lz / 2 - 1.0
    top, sides = _slab(shell, 2, lo=top_z), _slab(shell, 2, hi=top_z)
    blue, white = (0.0, 0.44, 0.77, 1.0), (0.96, 0.96, 0.97, 1.0)
    return _build(
        _Design(
            name="realsense_box",
            object_set="novel",
            mass_g=130.90,
            solids=[(camera, 72.0), (cable, 25.0), (rest, 33.9)],
            visuals=[
                *_bands_x(top, [-25.0], [blue, (0.20, 0.20, 0.22, 1.0)]),
                *_bands_x(sides, [-60.0], [blue, white]),
            ],
            collision=[_box_prim((-lx / 2, -ly / 2, -lz / 2), (lx / 2, ly / 2, lz / 2))],
            summary="camera retail box 145 x 75 x 55 mm, 72 g camera towards -x and top, 25 g cable at +x bottom",
            pose="lies flat on its largest face",
            material="paperboard",  # cardboard box
        ),
        params,
        cache_dir,
    )


def make_shaving_foam(params: CoacdParams = DEFAULT_PARAMS, cache_dir=None) -> ObjectModel:
    """Travel shaving-foam can, 134.36 g, 130 mm long, 45 mm diameter, cap at +x.

    Tinplate can 45 g, PP cap 7 g, 82.36 g of foam concentrate (0.95 g/cm^3) -- a can about
    60 % full -- lying low in the can body: the centre of mass sits 5.2 mm below the axis and
    12.6 mm towards the bottom (-x).
    """
    can = _revolve_x([(0, 0), (21, 0), (22.5, 2), (22.5, 96), (21.5, 98), (0, 98)])
    cap = _revolve_x([(0, 98), (22.7, 98), (22.7, 127), (20.7, 130), (0, 130)])
    contents, level = _liquid_filled(can, wall_g=45.0, content_g=82.36, content_density=0.95)
    blue, white, silver = (0.08, 0.25, 0.62, 1.0), (0.95, 0.95, 0.96, 1.0), (0.75, 0.76, 0.78, 1.0)
    return _build(
        _Design(
            name="shaving_foam",
            object_set="novel",
            mass_g=134.36,
            solids=[*contents, (cap, 7.0)],
            visuals=[
                *_bands_x(can, [3, 40, 60, 95], [silver, blue, white, blue, silver]),
                (cap, (0.85, 0.88, 0.93, 1.0)),
            ],
            collision=[_cyl_prim(22.5, 0, 98), _cyl_prim(22.7, 98, 130)],
            summary=f"shaving-foam can 45 x 130 mm, 82 g of foam filled to {level:+.1f} mm (axis 0)",
            pose="lies on its side, cap at +x",
            material="tinplate",  # the can body the pads close on
        ),
        params,
        cache_dir,
    )


def make_guangming(params: CoacdParams = DEFAULT_PARAMS, cache_dir=None) -> ObjectModel:
    """Guangming fresh-milk bottle, 304.29 g, 142 mm long, 64 mm diameter, cap at +x.

    HDPE bottle 18 g, cap 4 g, 282.29 g of milk (1.03 g/cm^3, 274 cm^3) filling the body
    lying on its side up to 12.5 mm above the axis: the centre of mass sits 6.2 mm below the
    axis and 11.6 mm towards the base.
    """
    body = _revolve_x(
        [(0, 0), (28, 0), (31, 2), (32, 5), (32, 92), (30, 100), (25, 110), (20, 118), (17, 122), (17, 128), (0, 128)]
    )
    cap = _revolve_x([(0, 128), (19.5, 128), (19.5, 141), (18.5, 142), (0, 142)])
    contents, level = _liquid_filled(body, wall_g=18.0, content_g=282.29, content_density=1.03)
    white, blue, red = (0.97, 0.97, 0.96, 1.0), (0.10, 0.42, 0.80, 1.0), (0.85, 0.10, 0.12, 1.0)
    return _build(
        _Design(
            name="guangming",
            object_set="novel",
            mass_g=304.29,
            solids=[*contents, (cap, 4.0)],
            visuals=[
                *_bands_x(body, [10, 45, 55, 90], [white, blue, red, blue, white]),
                (cap, (0.05, 0.32, 0.72, 1.0)),
            ],
            collision=[_union(body, cap)],
            summary=f"milk bottle 64 x 142 mm, 282 g of milk filled to {level:+.1f} mm (axis 0)",
            pose="lies on its side, cap at +x",
        ),
        params,
        cache_dir,
    )


def make_utility_knife(params: CoacdParams = DEFAULT_PARAMS, cache_dir=None) -> ObjectModel:
    """18 mm snap-off utility knife, 71.25 g, 130 mm: 110 mm handle, 20 mm of blade at +x.

    Front half of the handle (x > 60 mm: zinc nose, steel blade carrier and the blade's
    hidden part) 40 g, back half (plastic grip with steel rail) 28.15 g, slider 2 g, exposed
    steel blade 0.6 mm thick (1.1 g): the centre of mass sits 7.6 mm from the handle's middle
    towards the blade (2.4 mm behind the bounding-box centre, which the blade pulls forward).
    """
    handle_outline = [
        (0, -7),
        (3, -10),
        (60, -11),
        (100, -10),
        (110, -8),
        (110, 9),
        (100, 10),
        (10, 10),
        (2, 9),
        (0, 6),
    ]
    handle = _prism_z(handle_outline, -7.0, 7.0)
    back, front = _slab(handle, 0, hi=60.0), _slab(handle, 0, lo=60.0)
    slider = _box((40, 10, -3), (56, 13.5, 3))
    blade = _prism_z([(110, -7), (130, -7), (121, 8), (110, 8)], -0.3, 0.3)
    blade_g = STEEL * _volume_cm3(blade)
    yellow, black = (0.95, 0.72, 0.05, 1.0), (0.12, 0.12, 0.12, 1.0)
    return _build(
        _Design(
            name="utility_knife",
            object_set="novel",
            mass_g=71.25,
            solids=[(front, 40.0), (back, 71.25 - 40.0 - 2.0 - blade_g), (slider, 2.0), (blade, blade_g)],
            visuals=[
                (back, black),
                (front, yellow),
                (slider, (0.30, 0.30, 0.32, 1.0)),
                (blade, (0.82, 0.84, 0.87, 1.0)),
            ],
            collision=[handle, slider, blade],
            summary="snap-off utility knife 130 x 24.5 x 14 mm, metal front half and steel blade at +x",
            pose="lies flat on a side of the handle, blade at +x, slider at +y",
            material="plastic",  # the grip the pads close on
        ),
        params,
        cache_dir,
    )


#: Table I name -> (object set, builder). The registry is built from this table.
LIBRARY = {
    "screw": ("known", make_screw),
    "yogurt": ("known", make_yogurt),
    "tennis_container": ("known", make_tennis_container),
    "flashlight": ("known", make_flashlight),
    "metal_bar": ("known", make_metal_bar),
    "lays": ("novel", make_lays),
    "realsense_box": ("novel", make_realsense_box),
    "shaving_foam": ("novel", make_shaving_foam),
    "guangming": ("novel", make_guangming),
    "utility_knife": ("novel", make_utility_knife),
}
