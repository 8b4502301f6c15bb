#!/usr/bin/env python3
"""The DDS IDL a ROS 2 build makes of ros2/rdv_msgs/msg/*.msg, and a check that those .msg
files are the wire form of idl/rdv_msgs.idl (docs/interop.md).

ROS 2 is not installable here, so the tests prove that `--ros2` matches a ROS 2 node with a
Cyclone DDS client built from the IDL rosidl would generate. rosidl does it in two documented
steps, both applied here (the package needs nothing else):
  1. rosidl_adapter: .msg -> .idl. bool -> boolean, byte -> octet, char -> uint8,
     float32 -> float, float64 -> double, intN/uintN/string/wstring unchanged; T[] ->
     sequence<T>, T[<=N] -> sequence<T, N>, T[N] -> an array, string<=N -> string<N>;
     constants go into a module <Msg>_Constants.
  2. rosidl_generator_dds_idl: .idl -> DDS IDL, one file <Msg>_.idl per message: the module
     <package>::msg::dds_, the struct <Msg>_, every member and constant name with a trailing
     underscore, int8/uint8 -> octet, int16 -> short, uint16 -> unsigned short, int32 -> long,
     uint32 -> unsigned long, int64 -> long long, uint64 -> unsigned long long; no @key (ROS 2
     messages are keyless) and no extensibility annotation (final).
The type name a ROS 2 rmw registers, <package>::msg::dds_::<Msg>_, is that struct's scoped name.
Member names are not on the wire (XCDR1, final, no type information from the rdv processes),
only the order and the types are.

  ros2_dds_idl.py generate --out DIR [--package rdv_msgs] MSG...   writes DIR/<Msg>_.idl
  ros2_dds_idl.py check --idl idl/rdv_msgs.idl MSG...              the .msg files are the IDL's
                                                                   wire form (exit 1 naming the
                                                                   first difference)
  ros2_dds_idl.py selftest --idl idl/rdv_msgs.idl MSG...           check finds broken copies
Exit: 0 ok, 1 a difference or a malformed file, 2 bad usage.
"""

import argparse
import os
import re
import sys


class Malformed(Exception):
    pass


# ------------------------------------------------------------------ .msg parsing

MSG_PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
                  "int32", "uint32", "int64", "uint64", "string", "wstring"}
FIELD_NAME = re.compile(r"^[a-z][a-z0-9]*(_[a-z0-9]+)*$")
CONSTANT_NAME = re.compile(r"^[A-Z][A-Z0-9]*(_[A-Z0-9]+)*$")
MSG_TYPE = re.compile(r"^(?P<base>[a-z0-9]+)(<=(?P<strmax>\d+))?(?P<array>\[(?P<arr>(<=)?\d*)\])?$")


def parse_msg(name, text):
    """(constants, fields): constants [(type, NAME, value)], fields [(type, name)]."""
    constants, fields = [], []
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        where = "%s.msg:%d" % (name, lineno)
        parts = line.split(None, 1)
        if len(parts) != 2:
            raise Malformed("%s: expected 'type name', got %r" % (where, raw))
        type_, rest = parts
        m = MSG_TYPE.match(type_)
        if not m or m.group("base") not in MSG_PRIMITIVES:
            raise Malformed("%s: unsupported type %r (rdv_msgs uses primitive types only)" % (where, type_))
        if "=" in rest:
            cname, value = (s.strip() for s in rest.split("=", 1))
            if not CONSTANT_NAME.match(cname):
                raise Malformed("%s: constant name %r is not UPPER_CASE" % (where, cname))
            if m.group("array") or type_ in ("string", "wstring") or not re.match(r"^-?\d+$", value):
                raise Malformed("%s: only integer constants are supported, got %r" % (where, raw))
            constants.append((type_, cname, int(value)))
        else:
            fname = rest.split()[0]
            if len(rest.split()) > 1:
                raise Malformed("%s: default values are not used in rdv_msgs: %r" % (where, raw))
            if not FIELD_NAME.match(fname):
                raise Malformed("%s: field name %r is not lower_snake_case" % (where, fname))
            fields.append((type_, fname))
    return constants, fields


# ------------------------------------------------------------------ .msg -> DDS IDL

# Step 1 (rosidl_adapter) then step 2 (rosidl_generator_dds_idl), for the element type.
ADAPTER = {"bool": "boolean", "byte": "octet", "char": "uint8", "float32": "float", "float64": "double"}
DDS_IDL = {"int8": "octet", "uint8": "octet", "int16": "short", "uint16": "unsigned short",
           "int32": "long", "uint32": "unsigned long", "int64": "long long", "uint64": "unsigned long long"}


def idl_element(base, strmax):
    t = ADAPTER.get(base, base)
    t = DDS_IDL.get(t, t)
    if t in ("string", "wstring") and strmax:
        t += "<%s>" % strmax
    return t


def dds_member(type_, name):
    m = MSG_TYPE.match(type_)
    element = idl_element(m.group("base"), m.group("strmax"))
    if not m.group("array"):
        return "%s %s_;" % (element, name)
    arr = m.group("arr")
    if arr == "":
        return "sequence<%s> %s_;" % (element, name)
    if arr.startswith("<="):
        return "sequence<%s, %s> %s_;" % (element, arr[2:], name)
    return "%s %s_[%s];" % (element, name, arr)


def dds_idl(package, name, constants, fields):
    out = ["// The DDS IDL rosidl_generator_dds_idl makes of %s/msg/%s.msg" % (package, name),
           "// (written by tests/interop/ros2_dds_idl.py; docs/interop.md).", "",
           "module %s {" % package, "module msg {", "module dds_ {", ""]
    if constants:
        out.append("module %s_Constants {" % name)
        for type_, cname, value in constants:
            out.append("  const %s %s_ = %d;" % (idl_element(type_, None), cname, value))
        out += ["};", ""]
    out.append("struct %s_ {" % name)
    out += ["  " + dds_member(t, f) for t, f in fields]
    out += ["};", "", "};  // module dds_", "};  // module msg", "};  // module %s" % package, ""]
    return "\n".join(out)


# ------------------------------------------------------------------ the native IDL

IDL_TO_MSG = {"string": "string", "double": "float64", "float": "float32", "boolean": "bool",
              "long": "int32", "unsigned long": "uint32", "long long": "int64",
              "unsigned long long": "uint64", "short": "int16", "unsigned short": "uint16",
              "octet": "byte"}


def parse_idl(text):
    """(enums, structs): enums {Name: [enumerators]}, structs {Name: [(idl type, name)]}."""
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    enums = {m.group(1): [e.strip() for e in m.group(2).split(",") if e.strip()]
             for m in re.finditer(r"\benum\s+(\w+)\s*\{([^}]*)\}", text)}
    structs = {}
    for m in re.finditer(r"\bstruct\s+(\w+)\s*\{([^}]*)\}", text):
        members = []
        for decl in m.group(2).split(";"):
            decl = " ".join(decl.replace("@key", "").split())
            if not decl:
                continue
            type_, _, name = decl.rpartition(" ")
            members.append((type_.replace("< ", "<").replace(" >", ">"), name))
        structs[m.group(1)] = members
    return enums, structs


def check(idl_text, msgs):
    """msgs {Name: .msg text}. Returns the first difference, or None."""
    enums, structs = parse_idl(idl_text)
    if sorted(structs) != sorted(msgs):
        return "the IDL's structs %s and the .msg files %s differ" % (sorted(structs), sorted(msgs))
    for name, members in structs.items():
        constants, fields = parse_msg(name, msgs[name])
        if len(fields) != len(members):
            return "%s: %d fields in the .msg, %d members in the IDL" % (name, len(fields), len(members))
        want_constants = []
        for (msg_type, msg_name), (idl_type, idl_name) in zip(fields, members):
            if msg_name != idl_name:
                return "%s: field %r where the IDL has %r" % (name, msg_name, idl_name)
            if idl_type in enums:
                # XCDR1 encodes an enum as 32 bits: the field is an int32 with one constant per
                # enumerator, in order from 0.
                want = "int32"
                want_constants += [("int32", e, i) for i, e in enumerate(enums[idl_type])]
            elif idl_type in IDL_TO_MSG:
                want = IDL_TO_MSG[idl_type]
            elif idl_type.startswith("sequence<") and idl_type.endswith(">") and idl_type[9:-1] in IDL_TO_MSG:
                want = IDL_TO_MSG[idl_type[9:-1]] + "[]"  # an unbounded sequence of a basic type
            else:
                return "%s.%s: IDL type %r has no .msg mapping here" % (name, idl_name, idl_type)
            if msg_type != want:
                return "%s.%s: .msg type %s, the IDL's %s needs %s" % (name, msg_name, msg_type, idl_type, want)
        enum_names = {c[1] for c in want_constants}
        extra = [c for c in constants if c[1] not in enum_names]
        if [c for c in constants if c[1] in enum_names] != want_constants:
            return "%s: enum constants %s, the IDL's enums need %s" % (
                name, [c for c in constants if c[1] in enum_names], want_constants)
        for type_, cname, _ in extra:  # other constants (e.g. UavCommand's actions) are documentation
            if type_ != "int32":
                return "%s: constant %s is %s, not int32" % (name, cname, type_)
    return None


def read_msgs(paths):
    msgs = {}
    for p in paths:
        name = os.path.splitext(os.path.basename(p))[0]
        with open(p, encoding="utf-8") as f:
            msgs[name] = f.read()
    return msgs


def selftest(idl_text, msgs):
    """check() must accept the real files and reject every broken copy. Returns failures."""
    failures = []
    if check(idl_text, msgs) is not None:
        failures.append("the real files: " + check(idl_text, msgs))

    def mutated(name, old, new):
        broken = dict(msgs)
        assert old in broken[name], (name, old)
        broken[name] = broken[name].replace(old, new, 1)
        return broken

    cases = {
        "a type changed": mutated("UavState", "float64 energy_j", "float32 energy_j"),
        "an unsigned type made signed": mutated("UavState", "uint32 k", "int32 k"),
        "two fields swapped": mutated("UavState", "float64 x\nfloat64 y", "float64 y\nfloat64 x"),
        "a field dropped": mutated("MissionEvent", "string json_payload\n", ""),
        "a field renamed": mutated("UgvState", "float64 offset_m", "float64 offset"),
        "an enum constant renumbered": mutated("UavState", "UAV_FLYING=1", "UAV_FLYING=7"),
        "an enum constant dropped": mutated("RendezvousStatus", "int32 RDV_DONE=2\n", ""),
        "an enum field as uint8": mutated("MissionAnnouncement", "int32 state ", "uint8 state "),
        "a sequence as a string": mutated("RendezvousPlan", "string[] detour_path", "string detour_path"),
        "a message missing": {k: v for k, v in msgs.items() if k != "UavCommand"},
    }
    for what, broken in cases.items():
        if check(idl_text, broken) is None:
            failures.append("check accepted: " + what)
    return failures


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    g = sub.add_parser("generate")
    g.add_argument("--out", required=True)
    g.add_argument("--package", default="rdv_msgs")
    g.add_argument("msgs", nargs="+")
    for c in ("check", "selftest"):
        s = sub.add_parser(c)
        s.add_argument("--idl", required=True)
        s.add_argument("msgs", nargs="+")
    args = ap.parse_args(argv)
    try:
        msgs = read_msgs(args.msgs)
        if args.command == "generate":
            os.makedirs(args.out, exist_ok=True)
            for name, text in msgs.items():
                constants, fields = parse_msg(name, text)
                path = os.path.join(args.out, name + "_.idl")
                with open(path, "w", encoding="utf-8") as f:
                    f.write(dds_idl(args.package, name, constants, fields))
            return 0
        with open(args.idl, encoding="utf-8") as f:
            idl_text = f.read()
        if args.command == "check":
            diff = check(idl_text, msgs)
            if diff:
                print("ros2_dds_idl: %s does not match: %s" % (os.path.dirname(args.msgs[0]) or ".", diff),
                      file=sys.stderr)
                return 1
            print("ros2_dds_idl: %d .msg files are the wire form of %s" % (len(msgs), args.idl))
            return 0
        failures = selftest(idl_text, msgs)
        for f in failures:
            print("ros2_dds_idl selftest: " + f, file=sys.stderr)
        return 1 if failures else 0
    except (Malformed, OSError) as e:
        print("ros2_dds_idl: %s" % e, file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
