#!/usr/bin/env python3
"""Draws docs/images/editor-diagnostics-hover.png from a real `maherp lsp` session: the bundled
assembly task with an unknown slot inserted is opened through the protocol, and the server's own
responses (semantic tokens for the colours, the published diagnostic, a hover) are drawn onto
the source text. Nothing in the picture is typed in by hand except the edit itself.

usage: /usr/bin/python3 render.py MAHERP SOURCE_DIR OUT.png   (needs python3-pil, fonts-dejavu-core)
"""
import os
import re
import sys

from PIL import Image, ImageDraw, ImageFont

maherp, source_dir, out_png = sys.argv[1], sys.argv[2], sys.argv[3]
sys.path.insert(0, os.path.join(source_dir, "tests", "lsp"))
from lsp_client import Client  # noqa: E402

text = open(os.path.join(source_dir, "tasks", "assembly.task"), encoding="utf-8").read()
text = text.replace("      r meets g;\n      duration", "      r meets x;\n      duration")  # the inserted error
uri = "file://" + os.path.join(source_dir, "tasks", "assembly.task")
lines = text.split("\n")

c = Client([maherp, "lsp"])
init = c.request("initialize", {"capabilities": {}})["result"]
legend = init["capabilities"]["semanticTokensProvider"]["legend"]["tokenTypes"]
c.notify("textDocument/didOpen", {"textDocument": {"uri": uri, "languageId": "task", "version": 1, "text": text}})
diags = c.diagnostics(uri, 1)["diagnostics"]
data = c.request("textDocument/semanticTokens/full", {"textDocument": {"uri": uri}})["result"]["data"]
hover_line = next(i for i, l in enumerate(lines) if l.strip() == "i: insert_part;")
hover_col = lines[hover_line].index("insert_part") + 3
hover = c.request("textDocument/hover", {"textDocument": {"uri": uri},
                                         "position": {"line": hover_line, "character": hover_col}})["result"]
c.request("shutdown")
c.notify("exit", None)
c.proc.wait(10)

# decoded tokens: (line, start, length, type)
tokens, line, ch = [], 0, 0
for i in range(0, len(data), 5):
    dl, dc, n, t, _ = data[i:i + 5]
    line += dl
    ch = ch + dc if dl == 0 else dc
    tokens.append((line, ch, n, legend[t]))

colours = {"keyword": (197, 134, 192), "type": (78, 201, 176), "class": (78, 201, 176), "event": (156, 220, 254),
           "property": (220, 220, 170), "namespace": (78, 201, 176), "enumMember": (79, 193, 255),
           "number": (181, 206, 168), "string": (206, 145, 120), "comment": (106, 153, 85),
           "operator": (212, 212, 212), "function": (220, 220, 170), "parameter": (156, 220, 254),
           "variable": (156, 220, 254)}
font_path = "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf"
font = ImageFont.truetype(font_path, 15)
small = ImageFont.truetype(font_path, 14)
cw = font.getlength("m")
lh = 21
first, last = 21, 40  # the lines shown (0-based): composites pick and place
gutter = 60
width, height = 1100, (last - first + 1) * lh + 20
img = Image.new("RGB", (width, height), (30, 30, 30))
d = ImageDraw.Draw(img)


def xy(l, col):
    return gutter + col * cw, 10 + (l - first) * lh


for l in range(first, last + 1):
    x, y = xy(l, 0)
    d.text((8, y), f"{l + 1:>4}", font=font, fill=(110, 110, 110))
    d.text((x, y), lines[l], font=font, fill=(212, 212, 212))
    for (tl, ts, tn, tt) in tokens:
        if tl == l:
            d.text(xy(l, ts), lines[l][ts:ts + tn], font=font, fill=colours.get(tt, (212, 212, 212)))

# the diagnostic: a squiggle under its range and its message after the line, as an editor shows it
for dg in diags:
    s, e = dg["range"]["start"], dg["range"]["end"]
    if not first <= s["line"] <= last:
        continue
    x0, y0 = xy(s["line"], s["character"])
    x1, _ = xy(e["line"], e["character"])
    yb = y0 + lh - 3
    pts = [(x, yb + (2 if int((x - x0) / 3) % 2 else -1)) for x in range(int(x0), int(x1) + 1, 3)]
    d.line(pts, fill=(244, 71, 71), width=2)
    msg = f"  ■ {dg['code']}: {dg['message']}"
    d.text((xy(s["line"], len(lines[s["line"]]))[0] + 10, y0), msg, font=small, fill=(244, 71, 71))

# the hover: its markdown as plain text lines in a box under the word
value = hover["contents"]["value"]
plain = [re.sub(r"[`*]", "", ln) for ln in value.split("\n") if ln.strip()]
hs = hover["range"]["start"]
bx, by = xy(hs["line"] + 1, hs["character"])
bw = max(small.getlength(p) for p in plain) + 20
bh = len(plain) * 20 + 12
d.rectangle([bx, by + 4, bx + bw, by + 4 + bh], fill=(37, 37, 38), outline=(69, 69, 69))
for i, p in enumerate(plain):
    d.text((bx + 10, by + 10 + i * 20), p, font=small, fill=(204, 204, 204))
img.save(out_png)
print(f"render.py: wrote {out_png} ({len(diags)} diagnostics, hover {len(plain)} lines)")
