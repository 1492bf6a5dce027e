#!/usr/bin/env python3
"""Writes data/worlds/kitchen.xml (thesis Fig. 7.8) — run from the repository root.

The kitchen is generated because it repeats one pattern (cupboard units with
drawers and doors) 20+ times; edit the layout tables below, not the XML.
Robot at the origin looking +x; cupboard fronts at x = 1.0 (lower) and
x = 1.25 (upper); back wall at x = 1.6. Metres, kilograms (densities), degrees.
"""
import math

FRONT, WALL, DEPTH = 1.0, 1.6, 0.6          # lower cupboards: front face, wall, depth
PLINTH, TOP, WORKTOP = 0.10, 0.86, 0.04     # plinth height, carcass top, worktop thickness
UP_FRONT, UP_LO, UP_HI = 1.25, 1.45, 2.15   # upper cupboards: front face, bottom, top
GAP = 0.004                                  # between fronts

# lower units: (y0, y1, kind, spec); drawers: fronts as (z0, z1) bottom to top
LOWER = [
    (-0.9, -0.3, "drawers", [(0.10, 0.30), (0.30, 0.48), (0.48, 0.66), (0.66, 0.86)]),
    (-0.3, 0.3, "doors", None),   # under the sink
    (0.3, 0.9, "drawers", [(0.10, 0.38), (0.38, 0.62), (0.62, 0.86)]),
    (0.9, 1.5, "drawers", [(0.10, 0.40), (0.40, 0.66), (0.66, 0.86)]),
]
UPPER = [(-0.9, -0.3, 2), (-0.3, 0.3, 2), (0.3, 0.9, 2), (0.9, 1.5, 2)]  # (y0, y1, doors)
FRIDGE = (-1.55, -0.92, 1.85)  # y0, y1, height

out = []
def w(s=""): out.append(s)
def f(*v): return " ".join(f"{x:.4g}" for x in v)

def bar_handle(name, pos, axis, length, indent):
    """A bar handle (aluminium tube ø 24 mm) on two standoffs, as its own body."""
    half = length / 2
    sx = "0 0 1" if axis == "z" else "0 1 0"
    w(f'{indent}<body name="{name}" pos="{f(*pos)}">')
    w(f'{indent}  <geom name="{name}_bar" class="metal" type="capsule" size="0.012 {half:.4g}" pos="-0.045 0 0" zaxis="{sx}"/>')
    off = half - 0.03
    for k, s in enumerate((-off, off)):
        p = (-0.022, 0, s) if axis == "z" else (-0.022, s, 0)
        w(f'{indent}  <geom name="{name}_post{k}" class="metal" type="box" size="0.022 0.007 0.007" pos="{f(*p)}"/>')
    w(f'{indent}</body>')

def drawer(name, x, y0, y1, z0, z1, indent):
    """Drawer front 1 mm in front of x (no contact with the carcass) with a tray behind it,
    on a slide joint (pulls out to −x)."""
    yc, zc = (y0 + y1) / 2, (z0 + z1) / 2
    hy, hz = (y1 - y0) / 2 - GAP, (z1 - z0) / 2 - GAP
    w(f'{indent}<body name="{name}" pos="{f(x - 0.010, yc, zc)}">')
    w(f'{indent}  <joint name="{name}_slide" type="slide" axis="-1 0 0" range="0 0.45" class="drawer"/>')
    w(f'{indent}  <geom name="{name}_front" class="wood" type="box" size="0.009 {hy:.4g} {hz:.4g}"/>')
    th = hz - 0.03  # tray side height
    w(f'{indent}  <geom name="{name}_bottom" class="wood" type="box" size="0.25 {hy - 0.03:.4g} 0.006" pos="0.26 0 {-hz + 0.03:.4g}"/>')
    for k, s in enumerate((-1, 1)):
        w(f'{indent}  <geom name="{name}_side{k}" class="wood" type="box" size="0.25 0.006 {th / 2:.4g}" pos="0.26 {s * (hy - 0.04):.4g} {-hz + 0.03 + th / 2:.4g}"/>')
    w(f'{indent}  <geom name="{name}_back" class="wood" type="box" size="0.006 {hy - 0.03:.4g} {th / 2:.4g}" pos="0.5 0 {-hz + 0.03 + th / 2:.4g}"/>')
    bar_handle(f"{name}_handle", (-0.009, 0, hz - 0.05 if hz > 0.1 else 0), "y", min(0.36, 2 * hy - 0.1), indent + "  ")
    w(f'{indent}</body>')

def door(name, x, y0, y1, z0, z1, hinge_at_low_y, indent):
    """Door panel 1 mm in front of x with its hinge on a vertical edge; opens towards the robot (−x)."""
    hy, hz = (y1 - y0) / 2 - GAP, (z1 - z0) / 2 - GAP
    hinge_y = y0 + GAP if hinge_at_low_y else y1 - GAP
    s = 1 if hinge_at_low_y else -1
    rng = "0 110" if hinge_at_low_y else "-110 0"
    w(f'{indent}<body name="{name}" pos="{f(x - 0.010, hinge_y, (z0 + z1) / 2)}">')
    w(f'{indent}  <joint name="{name}_hinge" type="hinge" axis="0 0 1" range="{rng}" class="door"/>')
    w(f'{indent}  <geom name="{name}_panel" class="wood" type="box" size="0.009 {hy:.4g} {hz:.4g}" pos="0 {s * hy:.4g} 0"/>')
    bar_handle(f"{name}_handle", (-0.009, s * (2 * hy - 0.05), 0), "z", min(0.3, 2 * hz - 0.1), indent + "  ")
    w(f'{indent}</body>')

def carcass(name, x0, x1, y0, y1, z0, z1, dividers, indent, top=True):
    """Fixed cupboard carcass: sides, back, bottom, top (unless the worktop is) and dividers."""
    xc, yc, zc = (x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2
    hx, hy, hz, t = (x1 - x0) / 2, (y1 - y0) / 2, (z1 - z0) / 2, 0.009
    w(f'{indent}<body name="{name}" pos="{f(xc, yc, zc)}">')
    w(f'{indent}  <geom name="{name}_back" class="wood" type="box" size="{t} {hy:.4g} {hz:.4g}" pos="{hx - t:.4g} 0 0"/>')
    w(f'{indent}  <geom name="{name}_bottom" class="wood" type="box" size="{hx:.4g} {hy:.4g} {t}" pos="0 0 {-hz + t:.4g}"/>')
    if top:
        w(f'{indent}  <geom name="{name}_top" class="wood" type="box" size="{hx:.4g} {hy:.4g} {t}" pos="0 0 {hz - t:.4g}"/>')
    for k, y in enumerate([y0 + t] + dividers + [y1 - t]):
        w(f'{indent}  <geom name="{name}_side{k}" class="wood" type="box" size="{hx:.4g} {t} {hz:.4g}" pos="0 {y - yc:.4g} 0"/>')
    return xc, yc, zc

def kitchen():
    w('<!-- afford bundled world: a kitchen (thesis Fig. 7.8), generated by scripts/make_kitchen_world.py.')
    w('     Robot at the origin facing +x. Operable parts: drawers (slide joints), cupboard and fridge doors')
    w('     (hinge joints); ground-truth handles are the bodies named *_handle (docs/SIM.md). -->')
    w('<mujoco model="kitchen">')
    w('  <compiler angle="degree" autolimits="true"/>')
    w('  <option timestep="0.002"/>')
    w('  <size njmax="3000" nconmax="1000"/>')
    w('  <default>')
    w('    <geom friction="0.5 0.005 0.0001"/>')
    w('    <default class="wood"><geom density="650" rgba="0.93 0.90 0.82 1"/></default>')
    w('    <default class="metal"><geom density="2700" rgba="0.55 0.57 0.6 1" friction="0.4 0.005 0.0001"/></default>')
    w('    <default class="drawer"><joint damping="8" frictionloss="2" armature="0.05"/></default>')
    w('    <default class="door"><joint damping="0.5" frictionloss="0.3" armature="0.02"/></default>')
    w('  </default>')
    w('  <worldbody>')
    w('    <light pos="0 0 3" dir="0.3 0 -1"/>')
    w('    <geom name="floor" type="plane" size="0 0 0.1" rgba="0.55 0.5 0.45 1" friction="0.8 0.005 0.0001"/>')
    w(f'    <geom name="wall" type="plane" size="0 0 0.1" pos="{WALL} 0 0" zaxis="-1 0 0" rgba="0.85 0.85 0.8 1"/>')
    w('    <site name="robot_base" pos="0 0 0"/>')
    heads = [("head_center", 0, 35), ("head_left", 35, 30), ("head_right", -35, 30), ("head_down", 0, 60), ("head_up", 0, 5)]
    for name, yaw, pitch in heads:
        ya, pi = math.radians(yaw), math.radians(pitch)
        right = (math.sin(ya), -math.cos(ya), 0)
        up = (math.sin(pi) * math.cos(ya), math.sin(pi) * math.sin(ya), math.cos(pi))
        w(f'    <camera name="{name}" pos="0.05 0 1.55" xyaxes="{f(*right)} {f(*up)}"/>')
    # lower cupboards (one carcass) with drawers and doors
    y_lo, y_hi = LOWER[0][0], LOWER[-1][1]
    dividers = [u[1] for u in LOWER[:-1]]
    xc, yc, zc = carcass("lower_cupboards", FRONT, WALL, y_lo, y_hi, PLINTH, TOP, dividers, "    ", top=False)
    w(f'      <geom name="plinth" class="wood" type="box" size="{(WALL - FRONT) / 2 - 0.03:.4g} {(y_hi - y_lo) / 2:.4g} {PLINTH / 2:.4g}" pos="0.03 0 {-(TOP - PLINTH) / 2 - PLINTH / 2:.4g}" rgba="0.3 0.3 0.3 1"/>')
    for i, (y0, y1, kind, spec) in enumerate(LOWER):
        ind = "      "
        if kind == "drawers":
            for j, (z0, z1) in enumerate(spec):
                # positions are relative to the carcass body
                drawer(f"drawer_{i}{j}", FRONT - xc, y0 - yc, y1 - yc, z0 - zc, z1 - zc, ind)
        else:
            ym = (y0 + y1) / 2
            for k, (a, b, low) in enumerate(((y0, ym, True), (ym, y1, False))):
                door(f"sink_door_{k}", FRONT - xc, a - yc, b - yc, PLINTH - zc, TOP - zc, low, ind)
    w('    </body>')
    worktop()
    upper()
    fridge()
    objects()
    w('  </worldbody>')
    w('</mujoco>')

def worktop():
    """Worktop slab with a sink cut-out over the second unit, the basin and a tap."""
    z = TOP + WORKTOP / 2
    sy0, sy1, sx0, sx1 = -0.22, 0.22, FRONT + 0.08, WALL - 0.12
    y_lo, y_hi = LOWER[0][0], LOWER[-1][1]
    w(f'    <body name="worktop" pos="0 0 {z:.4g}">')
    hz, x0 = WORKTOP / 2, FRONT - 0.03
    def slab(n, xa, xb, ya, yb):
        w(f'      <geom name="{n}" type="box" size="{(xb - xa) / 2:.4g} {(yb - ya) / 2:.4g} {hz}" pos="{(xa + xb) / 2:.4g} {(ya + yb) / 2:.4g} 0" rgba="0.35 0.33 0.32 1" density="2600"/>')
    slab("worktop_left", x0, WALL, y_lo, sy0)
    slab("worktop_right", x0, WALL, sy1, y_hi)
    slab("worktop_front", x0, sx0, sy0, sy1)
    slab("worktop_back", sx1, WALL, sy0, sy1)
    w('    </body>')
    d = 0.18  # basin depth
    w(f'    <body name="sink" pos="{(sx0 + sx1) / 2:.4g} 0 {TOP + WORKTOP - d / 2:.4g}">')
    hx, hy = (sx1 - sx0) / 2, (sy1 - sy0) / 2
    steel = 'class="metal" rgba="0.75 0.77 0.8 1"'
    w(f'      <geom name="basin_bottom" {steel} type="box" size="{hx:.4g} {hy:.4g} 0.004" pos="0 0 {-d / 2:.4g}"/>')
    for k, (px, py, sx, sy) in enumerate(((hx, 0, 0.004, hy), (-hx, 0, 0.004, hy), (0, hy, hx, 0.004), (0, -hy, hx, 0.004))):
        w(f'      <geom name="basin_wall{k}" {steel} type="box" size="{sx:.4g} {sy:.4g} {d / 2:.4g}" pos="{px:.4g} {py:.4g} 0"/>')
    w(f'      <geom name="tap_column" {steel} type="cylinder" size="0.015 0.12" pos="{hx + 0.06:.4g} 0 {d / 2 + 0.12:.4g}"/>')
    w(f'      <geom name="tap_spout" {steel} type="capsule" size="0.012 0.09" pos="{hx - 0.02:.4g} 0 {d / 2 + 0.23:.4g}" zaxis="1 0 0"/>')
    w('    </body>')

def upper():
    y_lo, y_hi = UPPER[0][0], UPPER[-1][1]
    xc, yc, zc = carcass("upper_cupboards", UP_FRONT, WALL, y_lo, y_hi, UP_LO, UP_HI, [u[1] for u in UPPER[:-1]], "    ")
    for i, (y0, y1, n) in enumerate(UPPER):
        ym = (y0 + y1) / 2
        for k, (a, b, low) in enumerate(((y0, ym, True), (ym, y1, False))):
            door(f"upper_door_{i}{k}", UP_FRONT - xc, a - yc, b - yc, UP_LO - zc, UP_HI - zc, low, "      ")
    w('    </body>')

def fridge():
    y0, y1, h = FRIDGE
    hx, hy, hz = (WALL - FRONT) / 2, (y1 - y0) / 2, h / 2
    w(f'    <body name="fridge" pos="{(FRONT + WALL) / 2 + 0.02:.4g} {(y0 + y1) / 2:.4g} {hz:.4g}">')
    w(f'      <geom name="fridge_body" type="box" size="{hx - 0.02:.4g} {hy:.4g} {hz:.4g}" rgba="0.96 0.96 0.97 1" density="300"/>')
    door("fridge_door", -hx + 0.02 - 0.0, -hy, hy, -hz + 0.02, hz - 0.02, True, "      ")
    w('    </body>')

def objects():
    z = TOP + WORKTOP
    w('    <!-- loose objects on the worktop -->')
    w(f'    <body name="cup" pos="1.25 0.55 {z + 0.051:.4g}"><freejoint/>')
    w('      <geom name="cup_wall" type="cylinder" size="0.04 0.05" mass="0.25" rgba="0.8 0.2 0.15 1"/>')
    w('      <!-- invisible foot: a cylinder on a box gets one contact in MuJoCo 2.2 and rocks -->')
    w('      <geom name="cup_foot" type="box" size="0.027 0.027 0.0055" pos="0 0 -0.0455" mass="0.01" rgba="0 0 0 0"/>')
    w('      <geom name="cup_handle" type="capsule" size="0.007 0.025" pos="-0.05 0 0" mass="0.02" rgba="0.8 0.2 0.15 1"/>')
    w('    </body>')
    w(f'    <body name="box" pos="1.3 1.1 {z + 0.06:.4g}"><freejoint/>')
    w('      <geom name="box_shell" type="box" size="0.1 0.075 0.06" mass="0.5" rgba="0.75 0.6 0.35 1"/>')
    w('    </body>')
    w(f'    <body name="ball" pos="1.25 -0.6 {z + 0.065:.4g}"><freejoint/>')
    w('      <geom name="ball_shell" type="sphere" size="0.065" mass="0.3" rgba="0.2 0.4 0.85 1" condim="6" friction="0.6 0.02 0.001"/>')
    w('    </body>')

kitchen()
open("data/worlds/kitchen.xml", "w").write("\n".join(out) + "\n")
