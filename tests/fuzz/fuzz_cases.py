#!/usr/bin/python3
"""Bounded fuzz run of `pyrobed check` and `pyrobed run` (issue 16, docs/verification.md "Fuzzing").

usage: fuzz_cases.py --pyrobed BIN --cases DIR [--seed N] [--count N] [--malformed N]
                     [--minutes M] [--timeout S] [--work DIR]

(a) `--count` random valid-looking cases: a small case of the repository (cases/verify/small_bed*,
    cases/reacting/hot_cellulose.toml) with 1-3 of its keys (1 in half of the cases) redrawn from the schema's ranges
    (`pyrobed schema`): inside the range, at its edges, just outside it, of a wrong type; or its
    first insertion replaced by a particle CSV file, clean or with a particle outside the domain,
    a coincident or a deeply overlapping pair, a malformed row. Each is checked, then run for a
    few steps (time.steps 1-20).
(b) `--malformed` malformed files: truncated at a random byte, binary garbage, flipped bytes, huge
    numbers (1e400, 2^70), deep nesting (10,000 nested arrays, tables, inline tables), very long
    strings and keys, unicode and invalid UTF-8, an empty file; the same for the particle CSV.

A command passes when it exits with 0, 2 (input error, the message names the file or key) or 3
(numerical failure, with a message): never a signal, an abort, exit 1 or 4, an uncaught exception
("terminate called"), or a hang (--timeout seconds). A particle CSV the run rejects at the start
(exit 2) must be rejected by check too; other cases that check passes and run rejects are listed
as notes. The run stops after --count + --malformed cases or
--minutes minutes, whichever comes first. On failure it prints each failing case file and
command, and keeps the files under --work; exit 1. Exit-code meanings: docs/exit-codes.md.
"""
import argparse
import concurrent.futures
import math
import os
import random
import re
import shutil
import subprocess
import sys
import threading
import time
import tomllib
import traceback

BASE_CASES = ["verify/small_bed.toml", "verify/small_bed_thermal.toml", "verify/small_bed_feed.toml",
              "reacting/hot_cellulose.toml"]
# keys whose valid values scale the work of a few steps (particle count, grid size, step count):
# drawn within a factor of their base value, so that a valid case stays a small case
SIZE_KEYS = {"insert.diameter_m": (0.7, 3), "insert.spacing_m": (1, 3), "insert.count": (0.1, 2),
             "gas.cells": (0.5, 1.5), "time.steps": (0, 1), "feeders.diameter_m": (0.7, 2),
             "feeders.mass_flow_kg_s": (0.01, 10), "analysis.height_bins": (0.1, 10)}


class Raw(str):
    """A TOML value written verbatim (1e400, 2^70, deep nesting)."""


def toml_value(v):
    if isinstance(v, Raw):
        return str(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def is_table_array(v):
    return isinstance(v, list) and v and all(isinstance(x, dict) for x in v)


def toml_dump(doc, prefix=""):
    """TOML text of a dict of scalars, arrays, tables and arrays of tables."""
    out = []
    for k, v in doc.items():
        if not isinstance(v, dict) and not is_table_array(v):
            out.append(f"{k} = {toml_value(v)}")
    for k, v in doc.items():
        name = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            out.append(f"\n[{name}]")
            out.append(toml_dump(v, name))
        elif is_table_array(v):
            for t in v:
                out.append(f"\n[[{name}]]")
                out.append(toml_dump(t, name))
    return "\n".join(x for x in out if x)


def read_schema(pyrobed):
    """{section: [(key, type, allowed)]} from `pyrobed schema` (docs/case-reference.md)."""
    text = subprocess.run([pyrobed, "schema"], capture_output=True, text=True, check=True).stdout
    schema, section = {}, None
    for line in text.splitlines():
        m = re.match(r"## `\[\[?([^\]]+)\]\]?`", line)
        if m:
            section = m.group(1)
            schema[section] = []
            continue
        cells = [c.strip() for c in line.split("|")]
        if section and len(cells) > 5 and cells[1].startswith("`"):
            schema[section].append((cells[1].strip("`"), cells[2], cells[4]))
    return {s: keys for s, keys in schema.items() if keys}


def parse_range(allowed):
    """(lo, lo_closed, hi, hi_closed) of '(0, inf)', '[1, 1e9]', '[0, 2^63)'; None if none."""
    m = re.match(r"([\[(])\s*([^,]+),\s*([^\])]+)([\])])", allowed)
    if not m:
        return None

    def num(s):
        s = s.strip()
        if s.startswith("2^"):
            return float(2 ** int(s[2:]))
        return float(s)
    return num(m.group(2)), m.group(1) == "[", num(m.group(3)), m.group(4) == "]"


def draw_float(rng, rng_spec, base, mode, integer):
    lo, lo_c, hi, hi_c = rng_spec if rng_spec else (-math.inf, False, math.inf, False)
    if mode == "edge":
        choices = []
        if math.isfinite(lo):
            choices.append(lo if lo_c else (lo + 1 if integer else math.nextafter(lo, math.inf)))
        if math.isfinite(hi):
            choices.append(hi if hi_c else (hi - 1 if integer else math.nextafter(hi, -math.inf)))
        if not choices:
            choices = [1e300, -1e300, 5e-324]
        v = rng.choice(choices)
        return int(v) if integer else v
    if mode == "outside":
        choices = []
        if math.isfinite(lo):
            choices.append(lo - 1 if integer else (lo if not lo_c else math.nextafter(lo, -math.inf)))
        if math.isfinite(hi):
            choices.append(hi + 1 if integer else (hi if not hi_c else math.nextafter(hi, math.inf)))
        if not integer:
            choices += [math.nan, math.inf, -math.inf]
        if not choices:
            return None
        v = rng.choice(choices)
        return int(v) if integer else v
    # inside: near the base value when there is one, else across the range (log-uniform)
    for _ in range(100):
        if base is not None and rng.random() < 0.7:
            v = base * math.exp(rng.uniform(-3, 3)) if base != 0 else rng.uniform(-1, 1)
        else:
            a = lo if math.isfinite(lo) else -1e6
            b = hi if math.isfinite(hi) else 1e6
            if a > 0 and b / a > 100:
                v = math.exp(rng.uniform(math.log(a), math.log(b)))
            else:
                v = rng.uniform(a, b)
        if integer:
            v = int(round(v))
        if (v > lo or (lo_c and v == lo)) and (v < hi or (hi_c and v == hi)):
            return v
    return base


WRONG_TYPES = ["text", True, [1, 2], {"a": 1}, 1.5, 7, Raw("1979-05-27T07:32:00Z"), []]


def draw_value(rng, key, typ, allowed, base, section):
    """A new value for `key` of schema type `typ`, and the draw's mode."""
    mode = rng.choices(["inside", "edge", "outside", "wrong_type"], [60, 16, 12, 12])[0]
    if mode == "wrong_type":
        return rng.choice(WRONG_TYPES), mode
    size = SIZE_KEYS.get(f"{section}.{key}")
    if typ in ("float", "integer"):
        integer = typ == "integer"
        if size and mode == "inside" and isinstance(base, (int, float)):
            v = base * rng.uniform(*size)
            v = max(1, int(round(v))) if integer else v
            if key == "steps":
                v = rng.randint(0, 20)
                v -= v % 10  # a whole number of fluid steps of the small beds (10 DEM steps)
            return v, mode
        v = draw_float(rng, parse_range(allowed), base if isinstance(base, (int, float))
                       and not isinstance(base, bool) else None, mode, integer)
        if v is None:
            return rng.choice(WRONG_TYPES), "wrong_type"
        if size and mode == "edge" and abs(v) > 1e3 * max(1, abs(base or 1)):
            v = base  # the range's far edge of a size key is a huge case, not an edge case
        return v, mode
    if typ == "enum":
        values = re.findall(r"`([^`]+)`", allowed)
        if mode == "inside" or mode == "edge":
            return rng.choice(values), mode
        return rng.choice(["", values[0].upper(), values[0] + "_", "none?"]), mode
    if typ == "bool":
        return (rng.random() < 0.5) if mode in ("inside", "edge") else rng.choice([0, 1, "true"]), mode
    if typ in ("float3", "float2", "int3", "bool3", "string2"):
        n = int(typ[-1])
        if isinstance(base, list) and len(base) == n and mode in ("inside", "edge"):
            v = list(base)
            i = rng.randrange(n)
            if typ.startswith("float"):
                v[i] = v[i] * rng.uniform(0.5, 1.5) + rng.choice([0, 1e-4, -1e-4])
            elif typ == "int3":
                v[i] = max(1, int(v[i] * rng.uniform(0.5, 1.5)))
            elif typ == "bool3":
                v[i] = not v[i]
            return v, mode
        return rng.choice([[1.0] * (n + 1), [1.0] * (n - 1), [], ["a"] * n, [math.nan] * n,
                           [1e300] * n, [-1.0] * n]), mode
    if typ in ("string", "string_list"):
        s = rng.choice(["", "x" * 10000, "sänd✓", "../../etc/passwd", "a\tb", "sand"])
        return ([s] if typ == "string_list" else s), mode
    return rng.choice(WRONG_TYPES), "wrong_type"


def particle_csv(rng, doc):
    """Rows for the first insertion as a file: a small lattice inside the domain, then maybe one
    defect. Returns (text, defect)."""
    lo, hi = doc["domain"]["lo_m"], doc["domain"]["hi_m"]
    d = doc["insert"][0].get("diameter_m", 5e-4)
    a = 1.1 * d
    rows = []
    z = lo[2] + a / 2
    while z < lo[2] + 0.3 * (hi[2] - lo[2]) and len(rows) < 400:
        y = lo[1] + a / 2
        while y < hi[1] - a / 2:
            x = lo[0] + a / 2
            while x < hi[0] - a / 2:
                rows.append([x, y, z])
                x += a
            y += a
        z += a
    defect = rng.choice(["none", "outside", "coincident", "overlap", "touching", "bad_row",
                         "huge", "diameter", "empty"])
    lines = ["# x, y, z [, d] in metres"] + [f"{r[0]!r}, {r[1]!r}, {r[2]!r}" for r in rows]
    k = rng.randrange(len(rows)) if rows else 0
    if defect == "outside":
        axis = rng.randrange(3)
        p = list(rows[k])
        p[axis] = rng.choice([lo[axis] - d, hi[axis] + rng.uniform(0, 1), -1e300])
        lines.append(", ".join(repr(c) for c in p))
    elif defect == "coincident":
        lines.insert(rng.randrange(1, len(lines)), lines[1 + k])
    elif defect == "overlap":
        p = list(rows[k])
        p[2] += d * rng.uniform(0, 0.7)  # overlap 30-100 % of d, above 0.25
        lines.append(", ".join(repr(c) for c in p))
    elif defect == "touching":  # 2 % of d: accepted
        p = list(rows[k])
        p[0] += 0.98 * d if p[0] + 1.5 * d < hi[0] else -0.98 * d
        lines.append(", ".join(repr(c) for c in p))
    elif defect == "bad_row":
        lines.insert(rng.randrange(1, len(lines) + 1), rng.choice(
            ["1, 2", "1, 2, 3, 4, 5", "a, b, c", "0.001 0.001", ",,,", "0.001, 0.001, nan"]))
    elif defect == "huge":
        lines.append(rng.choice(["1e400, 0, 0", "0.001, 0.001, 0.001, 1e400",
                                 "0.001, 0.001, 0.001, -1", "0.001, 0.001, 0.001, 0"]))
    elif defect == "diameter":
        p = rows[k]
        lines[1 + k] = f"{p[0]!r}, {p[1]!r}, {p[2]!r}, {d * rng.choice([0.5, 1.0, 1.9])!r}"
    elif defect == "empty":
        lines = lines[:1]
    return "\n".join(lines) + "\n", defect


def key_present(doc, section, key):
    t = doc
    for p in section.split("."):
        t = t.get(p) if isinstance(t, dict) else None
        if isinstance(t, list) and t and isinstance(t[0], dict):
            t = t[0]
    return isinstance(t, dict) and key in t


def substeps(doc):
    """DEM steps per fluid step (time.steps must be a multiple of it), 1 without a gas."""
    try:
        if doc["gas"].get("model", "none") != "none":
            return max(1, round(doc["gas"]["dt_s"] / doc["time"]["dt_s"]))
    except (KeyError, TypeError, ZeroDivisionError, AttributeError, OverflowError, ValueError):
        pass  # a redrawn dt (inf, nan, a string): the case is bad input anyway
    return 1


def mutate_case(rng, schema, doc, base_dir):
    """1-3 keys redrawn, or the first insertion from a particle file. Returns (doc, notes, csv)."""
    notes, csv = [], None
    if rng.random() < 0.25:
        text, defect = particle_csv(rng, doc)
        ins = doc["insert"][0]
        for k in ("box_lo_m", "box_hi_m", "spacing_m", "count", "seed"):
            ins.pop(k, None)
        ins["kind"] = "file"
        ins["file"] = "particles.csv"
        notes.append(f"insert[0] from a particle file ({defect})")
        csv = (text, defect)
    for _ in range(rng.choice([1, 1, 2, 3]) if csv is None else rng.randint(0, 1)):
        present = [(s, k) for s in schema for k in schema[s] if key_present(doc, s, k[0])]
        if present and rng.random() < 0.7:  # mostly keys the case has (others may not apply)
            section, (key, typ, allowed) = rng.choice(present)
        else:
            section = rng.choice(list(schema))
            key, typ, allowed = rng.choice(schema[section])
        # the table holding the key: an array section's existing entry, else the section
        parts = section.split(".")
        t = doc
        for p in parts:
            nxt = t.get(p)
            if nxt is None:
                nxt = t[p] = [{}] if p in ("insert", "feeders", "materials", "pairs",
                                           "removal_boxes", "mass_inlets") else {}
            t = rng.choice(nxt) if isinstance(nxt, list) and nxt and isinstance(nxt[0], dict) \
                else nxt
            if not isinstance(t, dict):
                break
        if not isinstance(t, dict):
            continue
        value, mode = draw_value(rng, key, typ, allowed, t.get(key), parts[0])
        t[key] = value
        notes.append(f"{section}.{key} = {toml_value(value)[:60]} ({mode})")
    # insertion files relative to the base case resolved, so the case may live elsewhere
    for ins in doc.get("insert", []):
        f = ins.get("file")
        if isinstance(f, str) and f != "particles.csv" and not os.path.isabs(f):
            ins["file"] = os.path.join(base_dir, f)
    return doc, notes, csv


# ---- malformed files

def numeric_spans(text):
    return [m.span() for m in re.finditer(r"(?<=[=\[,] )-?[0-9][0-9.eE+-]*", text)]


def malformed_file(rng, base_text):
    """(kind, bytes) of a malformed case file."""
    kind = rng.choice(["truncated", "garbage", "flipped", "huge_number", "deep_array",
                       "deep_table", "deep_inline", "long_string", "long_key", "unicode",
                       "invalid_utf8", "empty", "nul", "duplicate"])
    b = base_text.encode()
    if kind == "truncated":
        return kind, b[:rng.randrange(len(b))]
    if kind == "garbage":
        return kind, bytes(rng.randrange(256) for _ in range(rng.randint(1, 4096)))
    if kind == "flipped":
        a = bytearray(b)
        for _ in range(rng.randint(1, 5)):
            a[rng.randrange(len(a))] = rng.randrange(256)
        return kind, bytes(a)
    if kind == "huge_number":
        spans = numeric_spans(base_text)
        s, e = rng.choice(spans)
        huge = rng.choice(["1e400", "-1e400", "1e-400", "1180591620717411303424",
                           "-9223372036854775809", "9223372036854775807", "0x7fffffffffffffffff",
                           "1_000_000_000_000_000_000_000", "nan", "-inf", "+0.0", "-0"])
        return kind, (base_text[:s] + huge + base_text[e:]).encode()
    if kind == "deep_array":
        return kind, (base_text + "\n[time2]\nx = " + "[" * 10000 + "]" * 10000 + "\n").encode()
    if kind == "deep_table":
        return kind, (base_text + "\n[" + ".".join(["a"] * 10000) + "]\nx = 1\n").encode()
    if kind == "deep_inline":
        return kind, (base_text + "\n[time3]\nx = " + "{a = " * 10000 + "1" + "}" * 10000
                      + "\n").encode()
    if kind == "long_string":
        return kind, base_text.replace('name = "sand"', 'name = "' + "s" * 1000000 + '"',
                                       1).encode() + b'\n[output2]\nx = "' + b"y" * 1000000 + b'"\n'
    if kind == "long_key":
        return kind, (base_text + "\n[time4]\n" + "k" * 100000 + " = 1\n").encode()
    if kind == "unicode":
        return kind, rng.choice([
            base_text.replace('"sand"', '"sänd✓\u202e"'),
            "\ufeff" + base_text,
            base_text + "\n[tīme]\n\"ключ\" = \"значение 🔥\"\n",
            base_text.replace("[time]", "[time] # ⏱ 時間"),
        ]).encode()
    if kind == "invalid_utf8":
        a = bytearray(b)
        p = rng.randrange(len(a))
        a[p:p] = rng.choice([b"\xff\xfe", b"\xc3", b"\xed\xa0\x80", b'"\x80"'])
        return kind, bytes(a)
    if kind == "empty":
        return kind, rng.choice([b"", b"\n\n  \t\n", b"# only a comment\n"])
    if kind == "nul":
        a = bytearray(b)
        a[rng.randrange(len(a))] = 0
        return kind, bytes(a)
    return kind, (base_text + "\n" + base_text).encode()  # duplicate


def malformed_csv(rng):
    kind = rng.choice(["garbage", "nul", "long_line", "huge", "truncated", "unicode", "many_columns"])
    good = "".join(f"{0.001 + 0.0006 * i!r}, 0.001, 0.001\n" for i in range(5))
    if kind == "garbage":
        return kind, bytes(rng.randrange(256) for _ in range(rng.randint(1, 2048)))
    if kind == "nul":
        return kind, good.encode().replace(b",", b"\0", 1)
    if kind == "long_line":
        return kind, (good + "0.001, " * 200000 + "\n").encode()
    if kind == "huge":
        return kind, (good + rng.choice(["1e400, 1, 1", "1e308, 1e308, 1e308",
                                         "0.001, 0.001, 0.001, 1e308", "-0, -0, -0"]) + "\n").encode()
    if kind == "truncated":
        return kind, good.encode()[:rng.randrange(1, len(good))]
    if kind == "unicode":
        return kind, ("\ufeff" + good + "０.001, 0.001, 0.001\n").encode()
    return kind, (good + ", ".join(["0.001"] * 1000) + "\n").encode()


# ---- running and judging

def judge(cmd_name, rc, out, timed_out, case_file):
    """None when the outcome is acceptable, else what is wrong."""
    if timed_out:
        return "no exit within the timeout (a hang?)"
    if rc < 0:
        return f"killed by signal {-rc}"
    if "terminate called" in out or "Aborted" in out or "Segmentation" in out:
        return "an uncaught exception or abort"
    if rc not in (0, 2, 3):
        return f"exit code {rc} (expected 0, 2 or 3)"
    if rc == 2:
        names = [os.path.basename(case_file), "particles.csv", "--set", "insert["]
        if not any(n in out for n in names) and not re.search(r"[a-z_]+\.[a-z_]+", out):
            return "exit 2 with a message that names neither the file nor a key"
    if rc == 3 and not out.strip():
        return "exit 3 without a message"
    return None


def run_cmd(cmd, timeout, env):
    try:
        r = subprocess.run(cmd, capture_output=True, timeout=timeout, env=env)
        out = (r.stdout + r.stderr).decode(errors="replace")
        return r.returncode, out, False
    except subprocess.TimeoutExpired as e:
        out = ((e.stdout or b"") + (e.stderr or b"")).decode(errors="replace")
        return None, out, True


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--pyrobed", required=True)
    ap.add_argument("--cases", required=True, help="the repository's cases/ directory")
    ap.add_argument("--seed", type=int, default=16)
    ap.add_argument("--count", type=int, default=40, help="random valid-looking cases")
    ap.add_argument("--malformed", type=int, default=40, help="malformed files")
    ap.add_argument("--minutes", type=float, default=0, help="stop after this long (0: no limit)")
    ap.add_argument("--timeout", type=float, default=60, help="seconds per command")
    ap.add_argument("--work", default="fuzz_work")
    ap.add_argument("--jobs", type=int, default=2, help="cases run at a time")
    args = ap.parse_args()

    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1")
    start = time.monotonic()
    schema = read_schema(args.pyrobed)
    bases = [os.path.join(args.cases, b) for b in BASE_CASES]
    texts = {b: open(b, encoding="utf-8").read() for b in bases}
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    failures, outcomes, disagreements = [], {}, []
    lock = threading.Lock()

    stop = threading.Event()  # the binary cannot be started: no point in going on

    def out_of_time():
        return stop.is_set() or (args.minutes > 0 and time.monotonic() - start > 60 * args.minutes)

    def execute(n, case_dir, case_file, cmds, notes, csv_defect=None):
        """Runs the commands in turn (no run after a check that found bad input); the files
        are removed when every outcome passes, kept otherwise."""
        codes, failed, keep = [], False, False
        for name, cmd in cmds:
            rc, out, timed_out = run_cmd(cmd, args.timeout, env)
            codes.append(rc)
            problem = judge(name, rc, out, timed_out, case_file)
            if problem is None and name == "run" and rc == 2 and codes[0] == 0:
                if csv_defect and "initial particles" in out:
                    problem = "run rejected the particle file at the start but check passed it"
                else:  # check passed what run rejects: listed, not a failure
                    line = next((x for x in out.splitlines() if x.startswith("error")), out[-200:])
                    keep = True
                    with lock:
                        disagreements.append((n, case_file, line[:1000]))
            with lock:
                outcomes[(name, rc)] = outcomes.get((name, rc), 0) + 1
                if problem:
                    failures.append((n, case_file, " ".join(cmd), problem, notes, out[-3000:]))
            if problem:
                failed = True
                break
            if name == "check" and rc == 2:
                break  # bad input: no run
        if not failed and not keep:
            shutil.rmtree(case_dir, ignore_errors=True)
            shutil.rmtree(os.path.join(args.work, f"run_{n:06d}"), ignore_errors=True)
        return len(codes)

    def random_case(n, seed):
        rng = random.Random(seed)
        base = rng.choice(bases)
        doc = tomllib.loads(texts[base])
        doc, notes, csv = mutate_case(rng, schema, doc, os.path.dirname(base))
        case_dir = os.path.join(args.work, f"case_{n:06d}")
        os.makedirs(case_dir)
        mutated_steps = any(x.startswith("time.steps") for x in notes)
        if not mutated_steps and isinstance(doc.get("time"), dict):
            k = substeps(doc)
            doc["time"]["steps"] = k * rng.randint(1, max(1, 20 // k))
        case_file = os.path.join(case_dir, "case.toml")
        with open(case_file, "w", encoding="utf-8") as f:
            f.write(f"# fuzz case {n} (seed {args.seed}) from {os.path.basename(base)}: "
                    + "; ".join(notes).replace("\n", " ") + "\n" + toml_dump(doc) + "\n")
        if csv:
            with open(os.path.join(case_dir, "particles.csv"), "w") as f:
                f.write(csv[0])
        run_dir = os.path.join(args.work, f"run_{n:06d}")
        return execute(n, case_dir, case_file,
                       [("check", [args.pyrobed, "check", case_file]),
                        ("run", [args.pyrobed, "run", case_file, "--overwrite", "--out", run_dir])],
                       notes, csv[1] if csv else None)

    def malformed_case(n, seed):
        rng = random.Random(seed)
        base = rng.choice(bases)
        case_dir = os.path.join(args.work, f"malformed_{n:06d}")
        os.makedirs(case_dir)
        case_file = os.path.join(case_dir, "case.toml")
        if rng.random() < 0.2:  # a malformed particle file under a valid case
            doc = tomllib.loads(texts[base])
            ins = doc["insert"][0]
            for k in ("box_lo_m", "box_hi_m", "spacing_m", "count", "seed"):
                ins.pop(k, None)
            ins.update(kind="file", file="particles.csv")
            doc["time"]["steps"] = substeps(doc)
            kind, data = malformed_csv(rng)
            kind = "csv_" + kind
            with open(os.path.join(case_dir, "particles.csv"), "wb") as f:
                f.write(data)
            data = toml_dump(doc).encode()
        else:
            kind, data = malformed_file(rng, texts[base])
        with open(case_file, "wb") as f:
            f.write(data)
        cmds = [("check", [args.pyrobed, "check", case_file])]
        if kind.startswith("csv_"):
            cmds.append(("run", [args.pyrobed, "run", case_file, "--overwrite", "--out",
                                 os.path.join(args.work, f"run_{n:06d}")]))
        return execute(n, case_dir, case_file, cmds,
                       [f"malformed: {kind} of {os.path.basename(base)}"])

    # every case's seed drawn up front: case n is the same case whatever --jobs and --minutes
    rng0 = random.Random(args.seed)
    tasks = [(random_case, n, rng0.getrandbits(64)) for n in range(args.count)]
    tasks += [(malformed_case, args.count + m, rng0.getrandbits(64)) for m in range(args.malformed)]
    done = {"random": 0, "malformed": 0, "commands": 0}

    def work(task):
        if out_of_time():
            return
        fn, n, seed = task
        try:
            k = fn(n, seed)
        except OSError:  # the binary cannot be started
            stop.set()
            with lock:
                failures.append((n, "-", "-", "cannot run pyrobed", [], traceback.format_exc()))
            k = 0
        except Exception:  # a bug of this driver: reported, the other cases go on
            with lock:
                failures.append((n, "-", "-", "fuzz driver error", [], traceback.format_exc()))
            k = 0
        with lock:
            done["random" if fn is random_case else "malformed"] += 1
            done["commands"] += k

    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        list(pool.map(work, tasks))
    made, m, commands = done["random"], done["malformed"], done["commands"]

    elapsed = time.monotonic() - start
    print(f"fuzz: seed {args.seed}: {made} random cases, {m} malformed files, {commands} "
          f"commands in {elapsed:.0f} s")
    for (name, rc), k in sorted(outcomes.items(), key=lambda x: (x[0][0], str(x[0][1]))):
        print(f"  {name:6s} exit {rc}: {k}")
    for n, case_file, line in sorted(disagreements):
        print(f"  note: case {n}: check passed, run stopped with exit 2: {line} ({case_file})")
    if made + m == 0:
        print("fuzz: FAILED: no case ran")
        return 1
    for i, (n, case_file, cmd, problem, notes, out) in enumerate(sorted(failures)):
        if i >= 20:
            print(f"FAILED case {n}: {problem}: {case_file}")
            continue
        print(f"\nFAILED case {n}: {problem}\n  case file: {case_file}\n  command: {cmd}\n"
              f"  draws: {'; '.join(notes)}\n  output (tail):\n" +
              "\n".join("    " + x for x in out.splitlines()[-25:]))
    if failures:
        print(f"\nfuzz: {len(failures)} failure(s); the files are kept under {args.work}")
        return 1
    print("fuzz: ok (every command exited with 0, 2 or 3 and a message)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
