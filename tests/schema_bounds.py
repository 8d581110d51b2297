#!/usr/bin/env python3
"""Walks the JSON Schemas' numeric bounds and tries each one on syntune's loader.

    schema_bounds.py SYNTUNE SCHEMA_DIR WORK_DIR FILE_OR_FOLDER...

For each FILE (an experiment or a tuning file), the schema is walked along the document:
$ref followed, if/then/else and anyOf taken where the document matches, every array
entry (the first two) and every object key visited. Each number met that the schema
bounds (minimum, maximum, exclusiveMinimum, exclusiveMaximum) gives two probes per bound:
the bound itself (accepted when the bound is inclusive, refused when exclusive) and a value
just beyond it (refused). A tuning file's bounded keys of `cost` and `optimiser` that it
does not give are added, so that every range of those sections is tried. An experiment is
walked in its resolved form (`syntune resolve`), where every key is written out.

Each probe is a file given to the schema (python3-jsonschema) and to `syntune validate`
(one process per probe, as many at once as there are cores).
They must agree:
  - schema refuses, loader accepts: the loader's range is wider than the schema's;
  - schema accepts, loader refuses at the probed key: the loader's is narrower.
A loader refusal at another key (Ts above the horizon when the horizon is probed) is a
constraint between values, which a schema cannot express: counted and listed, not an
error; so is a refusal at a key whose schema says, with "x-range-depends-on", that its
range depends on another value (c2 > 0 for relative degree 2 only). A value that more
than one alternative of an anyOf accepts (a scenario patch's "any object") is not probed. Exit status: 0 all agree, 1 some disagree, 2 bad usage, 3 no jsonschema.

It shares no code with syntune; it reuses only validate_schemas.py's schema loading.
"""
import concurrent.futures
import json
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
try:
    import validate_schemas as vs  # noqa: E402  (exits 3 without jsonschema)
except SystemExit:
    raise

BOUND_KEYS = ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum")
# A schema's annotation on a key whose allowed range depends on another value (c2 > 0
# only when the plant's relative degree is 2): the loader may be narrower there.
DEPENDS_KEY = "x-range-depends-on"
MAX_ENTRIES = 2  # array entries walked per array


class Walker:
    def __init__(self, schemas, validators):
        self.by_name = {s["$id"].rsplit("/", 1)[-1]: s for s in schemas.values()}
        self.validators = validators
        self.fmt_of_root = {id(s): fmt for fmt, s in schemas.items()}

    def resolve(self, node, root):
        """Follows $ref (in this schema, or another by file name) until a node has none."""
        seen = 0
        while isinstance(node, dict) and "$ref" in node and seen < 50:
            seen += 1
            ref = node["$ref"]
            name, _, fragment = ref.partition("#")
            if name:
                root = self.by_name[name]
            target = root
            for part in [p for p in fragment.split("/") if p]:
                target = target[part]
            extra = {k: v for k, v in node.items() if k != "$ref"}
            node = dict(target, **extra) if extra else target
        return node, root

    def matches(self, sub, root, instance):
        validator = self.validators[self.fmt_of_root[id(root)]]
        return validator.evolve(schema=dict(sub, **{"$defs": root.get("$defs", {})})).is_valid(
            instance)

    def walk(self, node, root, instance, path, out, depends=None):
        """Appends (path, bounds, integer, depends) for each bounded number of `instance`;
        `depends`, an annotation met on the way to this value, holds for all of it."""
        if isinstance(node, dict) and DEPENDS_KEY in node:
            depends = node[DEPENDS_KEY]
        node, root = self.resolve(node, root)
        if not isinstance(node, dict):
            return
        depends = node.get(DEPENDS_KEY, depends)
        if isinstance(instance, (int, float)) and not isinstance(instance, bool):
            bounds = {k: node[k] for k in BOUND_KEYS if k in node}
            if bounds:
                out.append((path, bounds, node.get("type") == "integer", depends))
        for sub in node.get("allOf", []):
            self.walk(sub, root, instance, path, out, depends)
        for key in ("anyOf", "oneOf"):
            # a value bounded only when one alternative takes it: a scenario patch's
            # disturbance, say, is also "any object" (checked once merged, by the loader)
            taken = [sub for sub in node.get(key, []) if self.matches(sub, root, instance)]
            if len(taken) == 1:
                self.walk(taken[0], root, instance, path, out, depends)
        if "if" in node:
            branch = "then" if self.matches(node["if"], root, instance) else "else"
            if branch in node:
                self.walk(node[branch], root, instance, path, out, depends)
        if isinstance(instance, dict):
            for key, sub in node.get("properties", {}).items():
                if key in instance:
                    self.walk(sub, root, instance[key], path + [key], out)
        if isinstance(instance, list) and "items" in node:
            for i, entry in enumerate(instance[:MAX_ENTRIES]):
                self.walk(node["items"], root, entry, path + [i], out, depends)

    def absent_leaves(self, node, root, instance, path, out):
        """Bounded number keys of an object schema that `instance` does not give."""
        node, root = self.resolve(node, root)
        if not isinstance(instance, dict) or not isinstance(node, dict):
            return
        for key, sub in node.get("properties", {}).items():
            leaf, _ = self.resolve(sub, root)
            if key in instance or not isinstance(leaf, dict):
                continue
            bounds = {k: leaf[k] for k in BOUND_KEYS if k in leaf}
            if bounds and leaf.get("type") in ("number", "integer"):
                out.append((path + [key], bounds, leaf.get("type") == "integer",
                            leaf.get(DEPENDS_KEY)))


def set_at(doc, path, value):
    target = doc
    for part in path[:-1]:
        target = target[part]
    target[path[-1]] = value


def probes(bounds, integer):
    """(value, the schema accepts it) for each bound: at it, and just beyond."""
    out = []
    for key, b in bounds.items():
        lower = key in ("minimum", "exclusiveMinimum")
        inclusive = key in ("minimum", "maximum")
        if integer:
            step = 1
        else:
            step = max(abs(b) * 1e-6, 1e-9)
        beyond = b - step if lower else b + step
        if integer:
            beyond = int(beyond)
            b = int(b)
        out.append((b, inclusive, key))
        if math.isfinite(beyond):
            out.append((beyond, False, key + " - step" if lower else key + " + step"))
    return out


def loader_verdict(syntune, path):
    """(accepted, the paths its problems are at)."""
    r = subprocess.run([syntune, "validate", path], capture_output=True, text=True, timeout=60)
    if r.returncode == 0:
        return True, []
    lead = path + ": "
    where = []
    for line in (r.stdout + r.stderr).splitlines():
        line = line.replace("syntune: error: ", "")
        if line.startswith(lead):
            rest = line[len(lead):]
            if rest.startswith("invalid "):
                continue  # the summary line: "invalid experiment file (2 problems)"
            where.append(rest.split(":", 1)[0].split(" = ", 1)[0].strip())
    return False, where


def main(argv):
    if len(argv) < 5:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    syntune, schema_dir, work = argv[1], argv[2], argv[3]
    schemas = vs.load_schemas(schema_dir)
    validators = vs.make_validators(schemas)
    walker = Walker(schemas, validators)
    os.makedirs(work, exist_ok=True)
    disagreements, constraints, count = [], [], 0
    pending = []  # (probe file, key, depends, label, schema verdict, expected verdict)
    names = []
    for arg in argv[4:]:  # files, or folders searched for them (but schema/)
        if os.path.isdir(arg):
            for folder, dirs, files in os.walk(arg):
                dirs[:] = sorted(d for d in dirs if d != "schema")
                names += [os.path.join(folder, f) for f in sorted(files) if f.endswith(".json")]
        else:
            names.append(arg)
    for name in names:
        with open(name, encoding="utf-8") as f:
            document = json.load(f)
        fmt = vs.format_of(document)
        if fmt == "experiment":
            r = subprocess.run([syntune, "resolve", name], capture_output=True, text=True)
            if r.returncode != 0:
                print("%s: syntune resolve failed: %s" % (name, r.stderr.strip()))
                return 2
            document = json.loads(r.stdout)
        elif fmt != "tuning":
            continue
        root = schemas[fmt]
        leaves = []
        walker.walk(root, root, document, [], leaves)
        if fmt == "tuning":
            for section in ("cost", "optimiser"):
                document.setdefault(section, {})
                node, sroot = walker.resolve(root["properties"][section], root)
                walker.absent_leaves(node, sroot, document[section], [section], leaves)
        # a relative experiment path keeps working from the probe folder
        if fmt == "tuning" and isinstance(document.get("experiment"), str):
            document["experiment"] = os.path.join(os.path.dirname(os.path.abspath(name)),
                                                  document["experiment"])
        for path, bounds, integer, depends in leaves:
            for value, schema_should_accept, which in probes(bounds, integer):
                doc = json.loads(json.dumps(document))
                set_at(doc, path, value)
                count += 1
                probe = os.path.join(work, "probe_%d.json" % count)
                with open(probe, "w", encoding="utf-8") as f:
                    json.dump(doc, f)
                label = "%s: %s = %r (%s %r)" % (os.path.basename(name), vs.json_path(path),
                                                  value, which, bounds[which.split(" ")[0]])
                pending.append((probe, vs.json_path(path), depends, label,
                                validators[fmt].is_valid(doc), schema_should_accept))
    # the loader's verdicts, several `syntune validate` processes at once (each probe is its
    # own file and process; the verdicts are read back in the probes' order)
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(2, os.cpu_count() or 1)) as pool:
        verdicts = list(pool.map(lambda p: loader_verdict(syntune, p[0]), pending))
    for (probe, text, depends, label, schema_ok, schema_should_accept), (loader_ok, where) in zip(
            pending, verdicts):
        if schema_ok != schema_should_accept:
            disagreements.append(label + ": the schema's walk and its validator differ")
        elif not schema_ok and loader_ok:
            disagreements.append(label + ": the schema refuses it, the loader accepts it")
        elif schema_ok and not loader_ok:
            if text in where and depends:
                constraints.append(label + ": refused there, as the schema says it "
                                   "may be (" + depends + ")")
            elif text in where:
                disagreements.append(label + ": the schema accepts it, the loader "
                                     "refuses it at that key")
            else:
                constraints.append(label + ": refused at " + ", ".join(where))
        os.remove(probe)
    print("schema_bounds.py: %d probes, %d disagreements, %d refused by a constraint between "
          "values" % (count, len(disagreements), len(constraints)))
    for line in constraints:
        print("  constraint: " + line)
    for line in disagreements:
        print("  DISAGREE: " + line)
    return 1 if disagreements else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
