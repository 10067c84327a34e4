#!/usr/bin/env python3
"""Neovim's built-in LSP client against `maherp lsp`: a copy of tasks/assembly.task with an unknown
slot inserted after non-ASCII text must give Neovim one E0306 error exactly there. Neovim converts
the server's UTF-16 positions to byte columns itself, so the expected column is the byte offset.

usage: neovim_test.py MAHERP SOURCE_DIR    (exit 77, skipped, when nvim is not installed)
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

maherp, source_dir = sys.argv[1], sys.argv[2]
nvim = shutil.which("nvim")
if not nvim:
    print("SKIPPED: nvim is not installed (Debian package neovim)")
    sys.exit(77)

text = open(os.path.join(source_dir, "tasks", "assembly.task"), encoding="utf-8").read()
old = "      r meets g;\n      duration within [0.4 s, 3.5 s];"
assert old in text
new_line = "      /* é🤖 */ r meets x;"
bad = text.replace(old, new_line + "\n      duration within [0.4 s, 3.5 s];")
line = bad.split("\n").index(new_line)          # 0-based, as Neovim's lnum
col = new_line.encode("utf-8").index(b"x")      # byte column, as Neovim's col

with tempfile.TemporaryDirectory() as tmp:
    task = os.path.join(tmp, "assembly.task")
    out = os.path.join(tmp, "diagnostics.jsonl")
    open(task, "w", encoding="utf-8").write(bad)
    env = dict(os.environ, MAHERP=os.path.abspath(maherp), TASK_FILE=task, OUT_FILE=out, XDG_STATE_HOME=tmp,
               XDG_DATA_HOME=tmp, XDG_CONFIG_HOME=tmp)
    script = os.path.join(source_dir, "tests", "lsp", "neovim_client.lua")
    r = subprocess.run([nvim, "--headless", "--clean", "-c", "luafile " + script], env=env, timeout=120,
                       capture_output=True, text=True)
    got = [json.loads(l) for l in open(out, encoding="utf-8")] if os.path.exists(out) else []

fail = []
if len(got) != 1:
    fail.append(f"expected one diagnostic, Neovim received {got} (nvim rc {r.returncode}, stderr {r.stderr!r})")
else:
    d = got[0]
    if (d["lnum"], d["col"], d["end_lnum"], d["end_col"]) != (line, col, line, col + 1):
        fail.append(f"range {d} != line {line}, columns {col}..{col + 1}")
    if d["severity"] != 1 or d["code"] != "E0306" or d["source"] != "maherp":
        fail.append(f"severity/code/source: {d}")
    if not d["message"].startswith("'x' is not a slot of composite 'pick'"):
        fail.append(f"message: {d['message']!r}")
for f in fail:
    print("FAIL:", f)
print(f"neovim test: {len(got)} diagnostics received, {len(fail)} failures")
sys.exit(1 if fail else 0)
