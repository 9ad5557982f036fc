#!/bin/sh
# bash completion (scripts/bash-completion/svbrdf): the commands, each
# command's options and the values of --device come from the tool itself;
# a configuration completes to *.json files and folders, a maps folder and
# --out to folders only; --set to the keys the configuration's object at
# the typed path takes, as the tool's own refusal of an unknown key lists
# them (fit's, a ring's, synth's), and to nothing under a path that is not
# a key or without a configuration; after KEY= to the names or booleans it
# takes. As the tool's own, these hold docs/config.md to the code: every
# object's keys, every key's names, as its tables list them.
. "$SRCDIR/tests/lib.sh"

if ! command -v bash >/dev/null 2>&1; then
    echo "SKIP: no bash"
    exit 77
fi
# offer WORDS...: what bash completion offers for the last word, sorted,
# one line (the tool as the first word)
cat >try.bash <<'BASH'
. "$SRCDIR/scripts/bash-completion/svbrdf"
COMP_WORDS=("$SVBRDF_BIN" "$@")
COMP_CWORD=$(( ${#COMP_WORDS[@]} - 1 ))
COMPREPLY=()
_svbrdf
printf '%s\n' "${COMPREPLY[@]}" | sort | tr '\n' ' ' | sed 's/ $//'
BASH
offer() { bash "$work/try.bash" "$@"; }
# expect DESCRIPTION "WANTED" WORDS...
expect() {
    desc=$1 want=$2
    shift 2
    got=$(offer "$@")
    [ "$got" = "$want" ] && pass "$desc: '$got'" || fail "$desc: got '$got', want '$want'"
}

expect "the commands, and help" "align compare devices export fit help inspect render report rig synth" ""
expect "a command's first letters" "render report" re
expect "the tool's options" "--help --version" --
expect "fit's options" "--device --dry-run" fit --d
expect "an option after the configuration" "--estimate-only" fit x.json --est
expect "render's" "--light" render maps --li
expect "inspect's" "--json" inspect c.json --j
expect "rig's" "--pin" rig c.json --pi
expect "compare's" "--devices" compare c.json --devices
# every option of every command's --help, and only those
expect "devices takes --json alone" "--json" devices --
expect "devices: no argument to offer" "" devices ""
expect "help: the commands" "render report" help re
expect "help takes one command" "" help fit ""
for cmd in synth inspect fit align render compare export report rig; do
    want=$("$SVBRDF_BIN" $cmd --help | grep -o -- '--[a-z][a-z-]*' | sort -u | tr '\n' ' ' | sed 's/ $//')
    [ "$(offer $cmd --)" = "$want" ] && pass "$cmd: the $(echo $want | wc -w) option(s) of its --help" ||
        fail "$cmd: '$(offer $cmd --)' against its --help's '$want'"
done
got=$(offer fit c.json --device "")
echo "$got" | grep -q "accelerator" && echo "$got" | grep -qw cpu && echo "$got" | grep -qw gpu &&
    echo "$got" | grep -qw 0 && pass "--device: the types and the indices svbrdf devices lists: '$got'" ||
    fail "--device: '$got'"

mkdir -p files/maps_a files/maps_b
: >files/a.json
: >files/b.json
: >files/notes.txt
cd files || exit 99
expect "a configuration: *.json and folders" "a.json b.json maps_a maps_b" fit ""
expect "a configuration's first letters" "a.json" inspect a
expect "a maps folder: folders only" "maps_a maps_b" render ""
expect "--out: folders only" "maps_a maps_b" fit a.json --out ""
expect "report --capture: *.json and folders" "a.json b.json maps_a maps_b" report maps_a --capture ""
expect "--tile: nothing to offer" "" fit a.json --tile ""
expect "compare --maps A B: both folders" "maps_a maps_b" compare --maps maps_a ""
cat >fit.json <<'JSON'
{"inputs": {"pattern": "x_%02d.png", "count": 6}, "rings": [{"theta_i": 45, "n": 6}]}
JSON
cat >synth.json <<'JSON'
{"scene": "uniform", "rings": [{"theta_i": 45, "n": 6}]}
JSON
expect "--set: fit's keys" "fit.retry_correlation fit.retry_residual" fit fit.json --set fit.ret
expect "--set: a ring's keys" "rings[0].sense" inspect fit.json --set "rings[0].s"
expect "--set: a key the configuration does not hold yet" "fit.one_ring_rule.alpha fit.one_ring_rule.prior fit.one_ring_rule.recentre fit.one_ring_rule.weight" \
    fit fit.json --out x --set fit.one_ring_rule.
expect "--set: render's --capture" "theta_max tile transfer" render maps_a --capture fit.json --set t
expect "--set: synth's keys" "noise.relative noise.shot" synth synth.json --set noise.
expect "--set: under a path that is not a key" "" fit fit.json --set fit.nokey.
expect "--set: no configuration" "" fit --set fit.
[ ! -e x ] && [ ! -e maps ] && pass "--set: completing wrote nothing" || fail "--set: completing wrote a folder"
# the keys of every object docs/config.md gives row by row (KEY.sub), and
# of a ring (its "rings[]" table), are the keys the tool takes there: for
# fit and for synth, at the top level too
python3 - "$SRCDIR/docs/config.md" >objects.txt <<'PY' || fail "read docs/config.md's keys"
import re, sys
cmd, table, keys = None, None, {}
for line in open(sys.argv[1]):
    m = re.match(r'(##+) (.*)', line)
    if m:
        h = re.match(r'## `svbrdf (fit|synth)`', line)
        if h:
            cmd, table = h.group(1), ''
        elif m.group(1) == '##':
            cmd = None
        else:
            table = 'rings[0]' if m.group(2) == '`rings[]`' else None
        continue
    cols = line.split('|')
    if cmd is None or table is None or len(cols) < 6:
        continue
    for name in re.findall(r'`([a-z0-9_.\[\]]+)`', cols[1]):
        path = (table + '.' if table else '') + name
        parts = path.replace('[]', '[0]').split('.')
        for depth in range(len(parts)):
            parent = '.'.join(parts[:depth])
            keys.setdefault((cmd, parent), set()).add(re.sub(r'\[0\]$', '', parts[depth]))
for (cmd, parent), names in sorted(keys.items()):
    if parent in ('', 'inputs', 'fit', 'fit.one_ring_rule', 'output', 'tile', 'flat_field', 'rings[0]',
                  'noise', 'population'):
        print(cmd, parent or '.', ' '.join(sorted(names)))
PY
[ "$(wc -l <objects.txt)" -ge 12 ] || fail "docs/config.md: only $(wc -l <objects.txt) objects found"
while read -r cmd parent want; do
    case $cmd in fit) config=fit.json ;; *) config=synth.json ;; esac
    prefix=$parent.
    [ "$parent" = . ] && prefix=
    got=$(offer "$cmd" "$config" --set "$prefix" | tr ' ' '\n' | sed "s/^$(echo "$prefix" | sed 's/[].[]/\\&/g')//" |
        grep -v '^comment$' | sort | tr '\n' ' ' | sed 's/ $//')
    [ "$got" = "$want" ] && pass "$cmd ${parent}: the $(echo $want | wc -w) keys docs/config.md lists" ||
        fail "$cmd ${parent}: the tool takes '$got', docs/config.md lists '$want'"
done <objects.txt
# after KEY= (bash breaks words at "="): the names the key takes, or true
# and false; nothing for a number. Every key docs/config.md gives as a
# string of listed names, or as a boolean, offers those (fit's under
# "svbrdf fit", synth's under "svbrdf synth")
expect "--set KEY=: a key's names" "beckmann" fit fit.json --set distribution = b
expect "--set KEY=VALUE as one word" "distribution=ggx" fit fit.json --set distribution=g
expect "--set KEY=: a boolean" "false true" fit fit.json --set fit.second_start = ""
expect "--set KEY=: a number" "" fit fit.json --set fit.loops = ""
# keys that take any text are probed with an empty one, which they refuse,
# and "comment", which takes anything, not at all: completing them runs
# nothing (synth would otherwise render its capture into "capture/")
expect "--set KEY=: synth's prefix" "" synth synth.json --set prefix = ""
expect "--set KEY=: comment" "" synth synth.json --set comment = ""
expect "--set comment.: nothing below it" "" synth synth.json --set comment.
expect "--set KEY=: fit's output.folder" "" fit fit.json --set output.folder = ""
[ ! -e capture ] && [ ! -e maps ] && pass "--set KEY=: completing wrote nothing" ||
    fail "--set KEY=: completing ran a command: $(ls -d capture maps 2>/dev/null)"
python3 - "$SRCDIR/docs/config.md" >enums.txt <<'PY' || fail "read docs/config.md's tables"
import re, sys
cmd = None
for line in open(sys.argv[1]):
    m = re.match(r'## `svbrdf (fit|synth)`', line)
    if m:
        cmd = m.group(1)
    elif line.startswith('## '):
        cmd = None
    cols = [c.strip() for c in line.split('|')]
    if not cmd or len(cols) < 6 or not re.fullmatch(r'`[a-z_.]+`', cols[1]):
        continue
    key, kind, allowed = cols[1].strip('`'), cols[2], cols[4]
    if kind == 'boolean':
        print(cmd, key, 'false true')
    elif kind == 'string' and re.fullmatch(r'(`[a-z0-9_]+`(, )?)+', allowed):
        print(cmd, key, ' '.join(sorted(re.findall(r'`([a-z0-9_]+)`', allowed))))
PY
[ "$(wc -l <enums.txt)" -ge 10 ] || fail "docs/config.md: only $(wc -l <enums.txt) keys of names or booleans found"
while read -r cmd key want; do
    case $cmd in fit) config=fit.json ;; *) config=synth.json ;; esac
    got=$(offer "$cmd" "$config" --set "$key" = "")
    [ "$got" = "$want" ] && pass "--set $key= ($cmd): '$got', as docs/config.md" ||
        fail "--set $key= ($cmd): '$got', docs/config.md: '$want'"
done <enums.txt
cd .. || exit 99
finish
