#!/usr/bin/env python3
"""Protocol test of `maherp lsp`: a scripted editor session over stdio, checking every response's
shape and values. The expected values follow by hand from tests/lsp/kitchen.task (10 Hz, so one
sample is 0.1 s); the diagnostics are also compared with `maherp check --json` on every file of
tests/diagnostics.

usage: protocol_test.py MAHERP SOURCE_DIR
"""
import json
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from lsp_client import Client  # noqa: E402

MAHERP, SOURCE_DIR = sys.argv[1], sys.argv[2]
KITCHEN = os.path.join(SOURCE_DIR, "tests", "lsp", "kitchen.task")
URI = "file://" + KITCHEN
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what, file=sys.stderr)


def rng(l1, c1, l2, c2):
    return {"start": {"line": l1, "character": c1}, "end": {"line": l2, "character": c2}}


def at(line, ch, uri=URI):
    return {"textDocument": {"uri": uri}, "position": {"line": line, "character": ch}}


def doc(uri=URI):
    return {"textDocument": {"uri": uri}}


text = open(KITCHEN, encoding="utf-8").read()
lines = text.split("\n")

c = Client([MAHERP, "lsp"])

# Before initialize every request is refused with ServerNotInitialized.
r = c.request("textDocument/hover", at(0, 0))
check(r.get("error", {}).get("code") == -32002, "request before initialize: -32002")

r = c.request("initialize", {"processId": None, "rootUri": None, "capabilities": {}})
caps = r["result"]["capabilities"]
check(caps["textDocumentSync"]["change"] == 1, "full document sync announced")
for cap in ["hoverProvider", "definitionProvider", "referencesProvider", "documentSymbolProvider",
            "foldingRangeProvider", "documentFormattingProvider"]:
    check(caps.get(cap) is True, f"capability {cap}")
check(caps["renameProvider"]["prepareProvider"] is True, "rename with prepare")
legend = caps["semanticTokensProvider"]["legend"]
check(caps["semanticTokensProvider"]["full"] is True and "keyword" in legend["tokenTypes"], "semantic tokens legend")
check(r["result"]["serverInfo"]["name"] == "maherp", "serverInfo")
c.notify("initialized", {})

# --- open: the fast checks publish first, then the consistency pass (the file has a composite)
c.notify("textDocument/didOpen", {"textDocument": {"uri": URI, "languageId": "task", "version": 1, "text": text}})
d1 = c.diagnostics(URI, 1)
check(d1["diagnostics"] == [], "clean file: no diagnostics (fast)")
d1b = c.diagnostics(URI, 1)
check(d1b["diagnostics"] == [], "clean file: no diagnostics (consistency)")

# --- hover
h = c.request("textDocument/hover", at(9, 12))["result"]
v = h["contents"]["value"]
check(h["contents"]["kind"] == "markdown", "hover is markdown")
check(h["range"] == rng(9, 10, 9, 15), "hover range is the name")
# within [0.1 s, 0.3 s] at 10 Hz: uniform over samples 1..3, mean 2 samples = 0.2 s, three equal bars
for part in ["label `reach`", "level 0 `movement`", "stream `hand`", "mean 0.2 s", "support [1, 3] samples",
             "[0.1 s, 0.3 s]", "`███`"]:
    check(part in v, f"hover reach has {part!r}: {v!r}")
v = c.request("textDocument/hover", at(10, 12))["result"]["contents"]["value"]
# exactly(0.5 s): a point mass on 5 samples
for part in ["label `grasp`", "mean 0.5 s", "support [5, 5] samples", "`█`"]:
    check(part in v, f"hover grasp has {part!r}: {v!r}")
v = c.request("textDocument/hover", at(6, 13))["result"]["contents"]["value"]
check("relation set `serial`: 2 of the 13 basic relations" in v and "before, meets" in v, f"hover serial: {v!r}")
v = c.request("textDocument/hover", at(14, 15))["result"]["contents"]["value"]
# two slots on one stream, r before|meets g: closure keeps the pair, its converse is after|met_by
for part in ["composite `pick`", "level 1 `action`", "- `r`: reach", "- `g`: grasp", "after propagation",
             "| **r** | equals | before, meets |", "| **g** | after, met_by | equals |"]:
    check(part in v, f"hover pick has {part!r}: {v!r}")
r = c.request("textDocument/hover", at(5, 0))
check(r["result"] is None, "hover on a blank line: null")

# --- definition
r = c.request("textDocument/definition", at(15, 11))["result"]
check(r == {"uri": URI, "range": rng(9, 10, 9, 15)}, f"definition of reach from a slot: {r}")
r = c.request("textDocument/definition", at(17, 15))["result"]
check(r == {"uri": URI, "range": rng(16, 6, 16, 7)}, f"definition of slot g: {r}")
r = c.request("textDocument/definition", at(17, 10))["result"]
check(r == {"uri": URI, "range": rng(6, 11, 6, 17)}, f"definition of relation set serial: {r}")
r = c.request("textDocument/definition", at(21, 17))["result"]
check(r == {"uri": URI, "range": rng(4, 10, 4, 14)}, f"definition of stream hand: {r}")
r = c.request("textDocument/definition", at(14, 15))["result"]
check(r == {"uri": URI, "range": rng(14, 14, 14, 18)}, f"definition of composite pick is itself: {r}")

# --- references: reach is declared on line 9 and used in slot r, the initial row and its own row
refs = c.request("textDocument/references", dict(at(23, 6), context={"includeDeclaration": True}))["result"]
want = [rng(9, 10, 9, 15), rng(15, 9, 15, 14), rng(22, 14, 22, 19), rng(23, 4, 23, 9)]
check(sorted(json.dumps(x["range"], sort_keys=True) for x in refs) == sorted(json.dumps(x, sort_keys=True) for x in want),
      f"references of reach: {refs}")
refs = c.request("textDocument/references", dict(at(23, 6), context={"includeDeclaration": False}))["result"]
check(len(refs) == 3, "references without the declaration")

# --- rename
r = c.request("textDocument/prepareRename", at(9, 11))["result"]
check(r == {"range": rng(9, 10, 9, 15), "placeholder": "reach"}, f"prepareRename: {r}")
check(c.request("textDocument/prepareRename", at(15, 6))["result"] is None, "prepareRename on a slot: null")
r = c.request("textDocument/rename", dict(at(23, 5), newName="approach"))["result"]
edits = r["changes"][URI]
check(len(edits) == 4 and all(e["newText"] == "approach" for e in edits), f"rename edits: {edits}")
check(sorted(json.dumps(e["range"], sort_keys=True) for e in edits) ==
      sorted(json.dumps(x, sort_keys=True) for x in want), "rename edits the four occurrences")
r = c.request("textDocument/rename", dict(at(23, 5), newName="before"))
check(r.get("error", {}).get("code") == -32602, "rename to a reserved word: -32602")
r = c.request("textDocument/rename", dict(at(23, 5), newName="grasp"))
check(r.get("error", {}).get("code") == -32803, "rename onto an existing label: -32803")
r = c.request("textDocument/rename", dict(at(23, 5), newName="2x"))
check(r.get("error", {}).get("code") == -32602, "rename to a non-name: -32602")

# --- completion
def labels_at(line, ch):
    res = c.request("textDocument/completion", at(line, ch))["result"]
    check(isinstance(res["items"], list) and res["isIncomplete"] is False, "completion list shape")
    return [i["label"] for i in res["items"]]

got = labels_at(15, 9)  # after "r: "
check({"reach", "grasp", "pick"} <= set(got) and "sampling" not in got, f"completion of a slot's label: {got}")
got = labels_at(3, 14)  # after the number of `sampling 10`
check(set(got) == {"s", "ms", "samples", "Hz"}, f"completion of units: {got}")
got = labels_at(17, 8)  # after slot r in a constraint: the 13 relations, any, and the set serial
check(set(got) == {"before", "meets", "overlaps", "starts", "during", "finishes", "equals", "after", "met_by",
                   "overlapped_by", "started_by", "contains", "finished_by", "any", "serial"}, f"relations: {got}")
got = labels_at(9, 4)  # a statement in a level
check(set(got) == {"label", "composite", "composition"}, f"level keywords: {got}")
got = labels_at(5, 2)  # a statement in the task
check(set(got) == {"sampling", "streams", "observation", "relation", "level", "admissible", "transitions",
                   "predictors"}, f"task keywords: {got}")
got = labels_at(23, 13)  # after "reach -> "
check(set(got) == {"reach", "grasp", "end"}, f"transition targets: {got}")
got = labels_at(9, 21)  # prefix "ha" of "hand" after `on`
check(got == ["hand"], f"stream completion with a prefix: {got}")

# --- documentSymbol
syms = c.request("textDocument/documentSymbol", doc())["result"]
check(len(syms) == 1 and syms[0]["name"] == "kitchen" and syms[0]["kind"] == 2, "task symbol")
kids = syms[0]["children"]
check([k["name"] for k in kids] == ["hand", "serial", "movement", "action"], f"task children: {[k['name'] for k in kids]}")
check([k["name"] for k in kids[2]["children"]] == ["reach", "grasp"], "level 0 children")
pick = kids[3]["children"][0]
check(pick["name"] == "pick" and pick["kind"] == 5 and [s["name"] for s in pick["children"]] == ["r", "g"],
      "composite with its slots")
check(pick["selectionRange"] == rng(14, 14, 14, 18) and pick["range"]["start"]["line"] == 14
      and pick["range"]["end"]["line"] == 18, f"composite ranges: {pick['range']}")

# --- folding: blocks end on the line before their closing brace
folds = c.request("textDocument/foldingRange", doc())["result"]
check(sorted((f["startLine"], f["endLine"]) for f in folds) == [(2, 25), (8, 10), (13, 18), (14, 17), (21, 24)],
      f"folding ranges: {folds}")

# --- semantic tokens: decode the relative encoding
data = c.request("textDocument/semanticTokens/full", doc())["result"]["data"]
check(len(data) % 5 == 0, "semantic tokens come in fives")
toks, line, ch = {}, 0, 0
for i in range(0, len(data), 5):
    dl, dc, n, t, m = data[i:i + 5]
    line += dl
    ch = ch + dc if dl == 0 else dc
    toks[(line, ch)] = (n, legend["tokenTypes"][t], m)
check(toks.get((9, 4)) == (5, "keyword", 0), f"`label` is a keyword: {toks.get((9, 4))}")
check(toks.get((9, 10)) == (5, "event", 1), f"`reach` is a label declaration: {toks.get((9, 10))}")
check(toks.get((9, 41)) == (3, "number", 0), "0.1 is a number")
check(toks.get((9, 45)) == (1, "type", 0), "s after a number is a unit")
check(toks.get((14, 14)) == (4, "class", 1), "pick is a composite declaration")
check(toks.get((17, 8)) == (6, "enumMember", 0), "serial used as a relation")
check(toks.get((0, 0), (0,))[0] == len(lines[0]) and toks[(0, 0)][1] == "comment", "a comment line")

# --- formatting: a badly laid out version of the file formats back to the file itself
messy = text.replace("  sampling 10 Hz;", "sampling   10Hz ;").replace("      r serial g;", "r   serial    g;")
c.notify("textDocument/didChange", {"textDocument": {"uri": URI, "version": 2}, "contentChanges": [{"text": messy}]})
c.diagnostics(URI, 2)
edits = c.request("textDocument/formatting", dict(doc(), options={"tabSize": 2, "insertSpaces": True}))["result"]
mlines = messy.split("\n")
check(len(edits) == 1 and edits[0]["newText"] == text, "formatting gives the canonical text")
check(edits and edits[0]["range"] == rng(0, 0, len(mlines) - 1, len(mlines[-1])), "formatting replaces everything")

# --- didChange: an error introduced (after non-ASCII text on its line) and fixed
bad = text.replace("      r serial g;", "      /* é🤖 */ r serial x;")
c.notify("textDocument/didChange", {"textDocument": {"uri": URI, "version": 3}, "contentChanges": [{"text": bad}]})
d = c.diagnostics(URI, 3)["diagnostics"]
# UTF-16: 6 spaces, "/* " 3, é 1 unit, 🤖 2 units, " */ " 4: r at 16, x at 25
check(len(d) == 1 and d[0]["code"] == "E0306" and d[0]["severity"] == 1 and d[0]["source"] == "maherp",
      f"E0306 for an unknown slot: {d}")
check(d and d[0]["range"] == rng(17, 25, 17, 26), f"E0306 range in UTF-16 units: {d and d[0]['range']}")
check(d and d[0]["message"].startswith("'x' is not a slot of composite 'pick'"), "E0306 message")
r = c.request("textDocument/hover", at(17, 16))["result"]
check(r is not None and r["range"] == rng(17, 16, 17, 17), "hover on slot r after the emoji")

# an inconsistency only the consistency pass finds: fast checks clean, then E0301 with its conflict
incons = text.replace("      r serial g;", "      r serial g;\n      g before r;")
c.notify("textDocument/didChange", {"textDocument": {"uri": URI, "version": 4}, "contentChanges": [{"text": incons}]})
fast = c.diagnostics(URI, 4)["diagnostics"]
check(fast == [], f"fast checks of the inconsistent version: {fast}")
full = c.diagnostics(URI, 4)["diagnostics"]
check(len(full) == 1 and full[0]["code"] == "E0301" and "composite 'pick' can never occur" in full[0]["message"],
      f"E0301 from the consistency pass: {full}")
if full:
    lines_named = {full[0]["range"]["start"]["line"]}
    for n in full[0].get("relatedInformation", []):
        check(n["location"]["uri"] == URI, "related information in the same document")
        if "part of the conflict" in n["message"]:
            lines_named.add(n["location"]["range"]["start"]["line"])
    check(lines_named == {17, 18}, f"the conflict is the two constraints: {lines_named}")

# fixed again
c.notify("textDocument/didChange", {"textDocument": {"uri": URI, "version": 5}, "contentChanges": [{"text": text}]})
check(c.diagnostics(URI, 5)["diagnostics"] == [], "fixed: no diagnostics")
check(c.diagnostics(URI, 5)["diagnostics"] == [], "fixed: consistency clean")

# a burst of versions: nothing older than the newest may be published after the newest's first publication
c.pending = [m for m in c.pending if m.get("method") != "textDocument/publishDiagnostics"]
for v in range(6, 16):
    t = incons if v % 2 else text
    c.notify("textDocument/didChange", {"textDocument": {"uri": URI, "version": v}, "contentChanges": [{"text": t}]})
last = c.diagnostics(URI, 15)
check(last["diagnostics"] == [], "newest version's fast diagnostics")
c.pending = [m for m in c.pending if m.get("method") != "textDocument/publishDiagnostics"]  # read before it
r = c.request("textDocument/documentSymbol", doc())  # a round trip: the worker had time to publish stale results
late = [m for m in c.pending if m.get("method") == "textDocument/publishDiagnostics"]
check(all(m["params"]["version"] == 15 for m in late), f"no stale publication after the newest: {[m['params']['version'] for m in late]}")
c.pending = [m for m in c.pending if m.get("method") != "textDocument/publishDiagnostics"]

# --- robustness
c.send_raw(b"Content-Length: 9\r\n\r\n{\"bad\": }")
r = c.wait(lambda m: "error" in m and m.get("id") is None)
check(r["error"]["code"] == -32700, "malformed JSON: -32700")
r = c.request("workspace/frobnicate", {})
check(r["error"]["code"] == -32601, "unknown method: -32601")
c.notify("workspace/frobnicated", {})  # unknown notification: ignored, no answer
r = c.request("textDocument/hover", at(9999, 0))
check("result" in r and r["result"] is None, "position past the document: null")
r = c.request("textDocument/hover", at(-1, 0))
check("result" in r and r["result"] is None, "negative position: null")
r = c.request("textDocument/hover", {"textDocument": {"uri": URI}})
check(r.get("error", {}).get("code") == -32602, "hover without a position: -32602")
r = c.request("textDocument/hover", {"textDocument": {"uri": URI}, "position": {"line": "x", "character": 0}})
check(r.get("error", {}).get("code") == -32602, "position of the wrong type: -32602")
r = c.request("textDocument/definition", at(0, 0, "file:///not/open.task"))
check(r.get("error", {}).get("code") == -32602, "request on a document not open: -32602")
c.send({"jsonrpc": "2.0", "id": {"an": "object"}, "method": "shutdown"})
r = c.wait(lambda m: "error" in m and m.get("id") is None)
check(r["error"]["code"] == -32600, "bad request id: -32600")
# a header block without Content-Length, then 10 MB of garbage bytes, then a good request
c.send_raw(b"Content-Type: nothing\r\n\r\n")
r = c.wait(lambda m: "error" in m and m.get("id") is None)
check(r["error"]["code"] == -32700, "header without Content-Length: -32700")
import random  # noqa: E402
rnd = random.Random(15)
garbage = bytes(rnd.randrange(256) for _ in range(1 << 20)) * 10
c.send_raw(garbage + b"\r\n\r\n")
r = c.request("textDocument/hover", at(9, 12), timeout=120)
check("result" in r and r["result"]["range"] == rng(9, 10, 9, 15), "server answers after 10 MB of garbage")
# a document of 10 MB of garbage text
junk = "".join(rnd.choice("{}();:|,->abc 0123456789.\n\"/*") for _ in range(1 << 20)) * 10
c.notify("textDocument/didOpen", {"textDocument": {"uri": "file:///tmp/junk.task", "version": 1, "text": junk}})
dj = c.diagnostics("file:///tmp/junk.task", 1, timeout=120)["diagnostics"]
check(len(dj) >= 1 and dj[0]["severity"] == 1, "10 MB of garbage text: errors published")
for method in ["textDocument/documentSymbol", "textDocument/foldingRange", "textDocument/semanticTokens/full",
               "textDocument/formatting"]:
    r = c.request(method, dict(doc("file:///tmp/junk.task"), options={}), timeout=120)
    check("result" in r, f"{method} on garbage answers")
r = c.request("textDocument/completion", at(5000, 3, "file:///tmp/junk.task"), timeout=120)
check("result" in r, "completion in garbage answers")
# the same garbage as one 10 MB line: positions on it must not cost a walk from the line's start each
line1 = junk.replace("\n", " ")
c.notify("textDocument/didChange", {"textDocument": {"uri": "file:///tmp/junk.task", "version": 2},
                                    "contentChanges": [{"text": line1}]})
dj = c.diagnostics("file:///tmp/junk.task", 2, timeout=120)["diagnostics"]
check(dj and all(x["range"]["start"]["line"] == 0 for x in dj if "code" in x), "one-line garbage: errors on line 0")
r = c.request("textDocument/semanticTokens/full", doc("file:///tmp/junk.task"), timeout=120)
check("result" in r and len(r["result"]["data"]) % 5 == 0, "semantic tokens of a 10 MB line")
# JSON nested 1 MB deep: parsed and rejected without exhausting the stack
deep = b"[" * (1 << 20) + b"]" * (1 << 20)
c.send_raw(b"Content-Length: %d\r\n\r\n" % len(deep) + deep)
r = c.wait(lambda m: "error" in m and m.get("id") is None, timeout=120)
check(r["error"]["code"] in (-32600, -32700), f"deeply nested JSON: {r['error']}")
c.notify("textDocument/didClose", doc("file:///tmp/junk.task"))
r = c.wait(lambda m: m.get("method") == "textDocument/publishDiagnostics" and m["params"]["uri"] == "file:///tmp/junk.task")
check(r["params"]["diagnostics"] == [], "didClose clears the diagnostics")

# --- the same diagnostics as `maherp check --json` on every diagnostics test file
diag_dir = os.path.join(SOURCE_DIR, "tests", "diagnostics")
compared = 0
for name in sorted(os.listdir(diag_dir)):
    if not name.endswith(".task"):
        continue
    path = os.path.join(diag_dir, name)
    raw = open(path, "rb").read()
    try:
        body = raw.decode("utf-8")
    except UnicodeDecodeError:
        continue  # not valid UTF-8: no editor sends it
    if not body.isascii():
        continue  # CLI columns count bytes; here they equal UTF-16 units only for ASCII
    cli = subprocess.run([MAHERP, "check", "--json", path], capture_output=True, text=True)
    ref = json.loads(cli.stdout)["diagnostics"]
    uri = "file://" + path
    c.notify("textDocument/didOpen", {"textDocument": {"uri": uri, "version": 1, "text": body}})
    got = c.diagnostics(uri, 1)["diagnostics"]
    code_only = re.sub(r"//[^\n]*|/\*.*?\*/", "", body, flags=re.S)
    if not any(g["severity"] == 1 for g in got) and re.search(r"\bcomposite\s+[A-Za-z_]", code_only):
        got = c.diagnostics(uri, 1)["diagnostics"]  # the consistency pass's publication
    got = [g for g in got if "code" in g]
    ok = len(got) == len(ref)
    for g, e in zip(got, ref):
        ok = ok and g["code"] == e["code"] and g["message"] == e["message"]
        ok = ok and g["range"] == rng(e["line"] - 1, e["column"] - 1, e["end_line"] - 1, e["end_column"] - 1)
        ok = ok and g["severity"] == {"error": 1, "warning": 2}[e["severity"]]
        notes = [(n["message"], n["location"]["range"]) for n in g.get("relatedInformation", [])]
        want_notes = [(n["message"], rng(n["line"] - 1, n["column"] - 1, n["end_line"] - 1, n["end_column"] - 1))
                      for n in e["notes"]]
        ok = ok and notes == want_notes
    check(ok, f"{name}: LSP diagnostics equal `maherp check --json`:\n  lsp {got}\n  cli {ref}")
    c.notify("textDocument/didClose", {"textDocument": {"uri": uri}})
    compared += 1
check(compared >= 100, f"compared {compared} diagnostics files")

# --- shutdown, then exit with status 0
r = c.request("shutdown")
check("result" in r and r["result"] is None, "shutdown: null result")
r = c.request("textDocument/hover", at(9, 12))
check(r.get("error", {}).get("code") == -32600, "request after shutdown: -32600")
c.notify("exit", None)
check(c.proc.wait(timeout=10) == 0, "exit after shutdown: status 0")

# --- stdin closing ends the server too, and exit without shutdown is status 1
c2 = Client([MAHERP, "lsp"])
c2.request("initialize", {"capabilities": {}})
check(c2.close() == 0, "end of stdin: clean exit")
c3 = Client([MAHERP, "lsp"])
c3.request("initialize", {"capabilities": {}})
c3.notify("exit", None)
check(c3.proc.wait(timeout=10) == 1, "exit without shutdown: status 1")

print(f"lsp protocol test: {compared} diagnostics files compared, {len(failures)} failures")
sys.exit(1 if failures else 0)
