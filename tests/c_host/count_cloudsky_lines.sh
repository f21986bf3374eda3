#!/usr/bin/env bash
# Prints how many lines of a host are there because of cloudsky: the non-blank lines that
# are not only a comment, between `/* cloudsky: begin */` and `/* cloudsky: end */`
# (the marker lines themselves are not counted). Default file: minimal_host.c next to
# this script. Fails on unbalanced or nested markers.
set -euo pipefail
file="${1:-$(dirname "$0")/minimal_host.c}"
awk '
    /\/\* cloudsky: begin \*\// { if (inside) { print FILENAME ":" FNR ": nested begin" > "/dev/stderr"; bad = 1; exit }
                                  inside = 1; next }
    /\/\* cloudsky: end \*\//   { if (!inside) { print FILENAME ":" FNR ": end without begin" > "/dev/stderr"; bad = 1; exit }
                                  inside = 0; next }
    inside {
        line = $0
        if (in_comment) {                       # inside a /* ... */ spanning lines
            if (index(line, "*/") == 0) next
            line = substr(line, index(line, "*/") + 2)
            in_comment = 0
        }
        while (match(line, /\/\*([^*]|\*+[^*\/])*\*+\//)) # drop complete /* ... */
            line = substr(line, 1, RSTART - 1) " " substr(line, RSTART + RLENGTH)
        if (index(line, "/*")) { line = substr(line, 1, index(line, "/*") - 1); in_comment = 1 }
        sub(/\/\/.*/, "", line)                 # drop // comments
        if (line ~ /[^ \t\r]/) count++
    }
    END {
        if (bad) exit 2
        if (inside) { print FILENAME ": begin without end" > "/dev/stderr"; exit 2 }
        print count + 0
    }
' "$file"
