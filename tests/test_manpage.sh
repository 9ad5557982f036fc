#!/bin/sh
# The manual page (docs/svbrdf.1.in, written as svbrdf.1 by make) against the
# tool it describes: every command `svbrdf --help` lists has its section,
# every option of every `svbrdf COMMAND --help` is named in that command's
# section, every environment variable the code reads (getenv in src/) is in
# ENVIRONMENT, the page make wrote has no placeholder left and names the
# installed kernel folder, and groff formats it without a warning.
. "$SRCDIR/tests/lib.sh"

page_in="$SRCDIR/docs/svbrdf.1.in"
page="$TOOLS/../svbrdf.1"
# the page's text with troff's escaped hyphens as plain ones
sed -e 's/\\-/-/g' -e 's/\\f[BIRP]//g' "$page_in" >page.txt

"$SVBRDF" --help >help.txt 2>&1 || fail "svbrdf --help"
commands=$(sed -n 's/^  \([a-z][a-z]*\) .*/\1/p' help.txt)
[ "$(echo "$commands" | wc -w)" -ge 10 ] && pass "svbrdf --help lists $(echo $commands | wc -w) commands" ||
    fail "svbrdf --help lists only: $commands"

for cmd in $commands; do
    # the command's section: from its .SS lines to the next .SS of another
    # command or the next .SH
    awk -v c="$cmd" '
        /^\.SH/ { on = 0 }
        /^\.SS / { on = ($2 == c) }
        on' page.txt >section.txt
    if [ ! -s section.txt ]; then
        fail "$cmd: no section '.SS $cmd' in the manual page"
        continue
    fi
    "$SVBRDF" "$cmd" --help >chelp.txt 2>&1 || fail "svbrdf $cmd --help"
    missing=
    for opt in $(grep -o -- '--[a-z][a-z-]*' chelp.txt | sort -u); do
        [ "$opt" = --help ] && continue
        grep -q -e "$opt\([^a-z-]\|\$\)" section.txt || missing="$missing $opt"
    done
    nopt=$(grep -o -- '--[a-z][a-z-]*' chelp.txt | sort -u | grep -vc -- '^--help$')
    [ -z "$missing" ] && pass "$cmd: the $nopt option(s) of its --help are in its section" ||
        fail "$cmd: options of its --help missing from its section:$missing"
done

# a command or option the page names that the tool does not have
for cmd in $(sed -n 's/^\.SS \([a-z]*\).*/\1/p' page.txt | sort -u); do
    echo "$commands" | grep -qx "$cmd" || fail "the page has a section for '$cmd', which svbrdf --help does not list"
done

awk '/^\.SH ENVIRONMENT/ { on = 1; next } /^\.SH/ { on = 0 } on' page.txt >env.txt
vars=$(cat "$SRCDIR"/src/*.c "$SRCDIR"/src/*.cpp | grep -o 'getenv("[A-Z_]*")' | sed 's/getenv("\(.*\)")/\1/' | sort -u)
missing=
for v in $vars; do
    grep -q "$v" env.txt || missing="$missing $v"
done
[ -z "$missing" ] && pass "ENVIRONMENT names the $(echo $vars | wc -w) variables the code reads" ||
    fail "ENVIRONMENT lacks:$missing"

if [ ! -f "$page" ]; then
    fail "make did not write $page"
else
    grep -n '@[A-Za-z_]*@' "$page" >left.txt && fail "placeholders left in svbrdf.1: $(head -3 left.txt)" ||
        pass "svbrdf.1 has no placeholder left"
    # the kernel folder the page names is the one an installed binary reads
    grep -q "^\.I .*/share/svbrdf/kernels/\$" "$page" && pass "svbrdf.1 names the installed kernel folder" ||
        fail "svbrdf.1 does not name the installed kernel folder"
    if command -v groff >/dev/null 2>&1; then
        # All warnings but "break": an installed path is one word that troff
        # cannot break or adjust, and how long it is depends on --prefix
        # (distcheck's is over 60 characters), not on the page.  The page is
        # also linted with a long prefix put in, so a local build meets what
        # distcheck meets.
        long=/a/very/long/prefix/of/the/kind/make/distcheck/installs/into/_build/sub/_inst
        sed "s|^\.I /.*/share/|.I $long/share/|" "$page" >long.1
        for copy in "$page" long.1; do
            if groff -man -Tutf8 -ww -Wbreak -z "$copy" >groff.txt 2>&1 && [ ! -s groff.txt ]; then
                pass "groff formats $(basename "$copy") without a warning"
            else
                fail "groff warns on $(basename "$copy")"
                head -5 groff.txt
            fi
        done
    else
        echo "groff not installed: the page's troff not checked"
    fi
fi
finish
