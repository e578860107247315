"""Everyday devices and other items: lightbulb, apple, banana, phone, mouse, game controller, stapler,
power drill, camera, binoculars, headphones, eyeglasses."""

from __future__ import annotations

import numpy as np

from afforddex_core.data.objects.catalog import Params, category
from afforddex_core.data.objects.pieces import Piece, arc, box, capsule, cylinder, sphere


@category("lightbulb", ("bulb", "base"), rb=(0.028, 0.035), base=(0.022, 0.03))
def lightbulb(p: Params) -> list[Piece]:
    rb, b = p["rb"], p["base"]
    return [cylinder("base", (0, 0, 0), (0, 0, b), 0.0135), cylinder("bulb", (0, 0, b - 0.002), (0, 0, b + 0.02), 0.018),
            sphere("bulb", (0, 0, b + 0.012 + rb), rb)]


@category("apple", ("body",), r=(0.034, 0.045))
def apple(p: Params) -> list[Piece]:
    r = p["r"]
    return [cylinder("body", (0, 0, 0), (0, 0, 0.3 * r), 0.55 * r), sphere("body", (0, 0, 0.95 * r), r),
            capsule("body", (0, 0, 1.8 * r), (0.004, 0, 2.1 * r), 0.003)]


@category("banana", ("body",), bend=(0.09, 0.12), r=(0.015, 0.019))
def banana(p: Params) -> list[Piece]:
    return arc("body", (0, -p["bend"], p["r"]), p["bend"], p["r"], np.radians(50), np.radians(130), 5, plane="xy")


@category("phone", ("body", "screen"), support="base", w=(0.068, 0.078), l=(0.14, 0.165), t=(0.008, 0.01))
def phone(p: Params) -> list[Piece]:
    w, L, t = p["w"], p["l"], p["t"]
    return [box("body", (0, 0, t / 2), (L / 2, w / 2, t / 2)),
            box("screen", (0, 0, t + 0.0004), (L / 2 - 0.004, w / 2 - 0.003, 0.0008))]


@category("mouse", ("body",), w=(0.055, 0.065), l=(0.1, 0.12), h=(0.03, 0.04))
def mouse(p: Params) -> list[Piece]:
    w, L, h = p["w"], p["l"], p["h"]
    return [box("body", (0, 0, h * 0.3), (L / 2, w / 2, h * 0.3)),
            capsule("body", (-L / 2 + w / 2, 0, h - w / 2), (L / 2 - w / 2, 0, h - w / 2), w / 2 * 0.98)]


@category("gamecontroller", ("handle", "body"), w=(0.1, 0.12), grip=(0.045, 0.06))
def gamecontroller(p: Params) -> list[Piece]:
    w, g = p["w"], p["grip"]
    out = [box("body", (0, 0, 0.02), (w / 2, 0.03, 0.018))]
    for side in (1, -1):
        out.append(capsule("handle", (side * (w / 2 - 0.012), -0.01, 0.02), (side * (w / 2 + 0.005), -0.01 - g, 0.02), 0.018))
    return out


@category("stapler", ("top", "base"), l=(0.14, 0.18), w=(0.035, 0.045))
def stapler(p: Params) -> list[Piece]:
    L, w = p["l"], p["w"]
    return [box("base", (0, 0, 0.006), (L / 2, w / 2, 0.006)),
            box("top", (0.004, 0, 0.022), (L / 2 - 0.006, w / 2 - 0.004, 0.012)),
            box("top", (-L / 2 + 0.012, 0, 0.012), (0.012, w / 2 - 0.004, 0.004))]


@category("powerdrill", ("handle", "trigger", "body"), length=(0.16, 0.2), r=(0.026, 0.032), grip=(0.09, 0.12))
def powerdrill(p: Params) -> list[Piece]:
    L, r, g = p["length"], p["r"], p["grip"]
    top = 0.04 + g + r
    return [box("body", (-0.02, 0, 0.02), (0.05, 0.04, 0.02)),  # battery
            box("handle", (-0.02, 0, 0.04 + g / 2), (0.022, 0.018, g / 2 + 0.004), pitch=0.2),
            cylinder("body", (-0.06, 0, top), (L - 0.06, 0, top), r),
            cylinder("body", (L - 0.062, 0, top), (L - 0.02, 0, top), r * 0.45),
            box("trigger", (0.01, 0, top - r - 0.014), (0.006, 0.007, 0.012))]


@category("camera", ("body", "lens"), w=(0.11, 0.14), h=(0.07, 0.09), lens=(0.04, 0.07), rl=(0.024, 0.032))
def camera(p: Params) -> list[Piece]:
    w, h = p["w"], p["h"]
    return [box("body", (0, 0, h / 2), (w / 2, 0.035, h / 2)),
            cylinder("lens", (0, -0.033, h * 0.45), (0, -0.033 - p["lens"], h * 0.45), p["rl"])]


@category("binoculars", ("body", "eyepiece"), length=(0.1, 0.13), r=(0.022, 0.027))
def binoculars(p: Params) -> list[Piece]:
    L, r = p["length"], p["r"]
    out = [box("body", (0, 0, r), (L * 0.3, 0.03, r * 0.6))]
    for side in (1, -1):
        out += [cylinder("body", (-L / 2, side * 0.037, r), (L / 2, side * 0.037, r), r),
                cylinder("eyepiece", (-L / 2 + 0.002, side * 0.037, r), (-L / 2 - 0.022, side * 0.037, r), 0.015)]
    return out


@category("headphones", ("headband", "earcup"), support="stand", span=(0.075, 0.09), cup=(0.035, 0.045))
def headphones(p: Params) -> list[Piece]:
    s, c = p["span"], p["cup"]
    out = arc("headband", (0, 0, c + 0.02), s, 0.012, 0.0, np.pi, 8, plane="xz")
    for side in (1, -1):
        out.append(cylinder("earcup", (side * (s - 0.012), 0, c), (side * (s + 0.02), 0, c), c))
    return out


@category("eyeglasses", ("frame", "temple", "lens"), rl=(0.021, 0.027), temple=(0.11, 0.14))
def eyeglasses(p: Params) -> list[Piece]:
    rl, t = p["rl"], p["temple"]
    out: list[Piece] = []
    for side in (1, -1):
        cx = side * (rl + 0.009)
        out += arc("frame", (cx, 0, rl + 0.003), rl, 0.003, 0, 2 * np.pi, 10, plane="xz")
        out.append(cylinder("lens", (cx, -0.0015, rl + 0.003), (cx, 0.0015, rl + 0.003), rl))
        out.append(capsule("temple", (side * (2 * rl + 0.01), 0, rl * 1.4), (side * (2 * rl + 0.014), t, rl * 0.6), 0.003))
    out.append(capsule("frame", (-0.01, 0, 1.6 * rl), (0.01, 0, 1.6 * rl), 0.003))
    return out
