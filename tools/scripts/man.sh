#!/bin/bash
# man.sh PROGRAM VERSION — a section-1 man page from PROGRAM --help, in the same words: NAME from
# the help's first sentence, the usage line as SYNOPSIS, the rest as it is.
set -euo pipefail
prog=$1 version=$2
name=$(basename "$prog")
help=$("$prog" --help)
esc() { sed -e 's/\\/\\e/g' -e 's/^\./\\\&./' -e "s/^'/\\\\\\&'/"; }
summary=$(printf '%s\n' "$help" | awk 'NR>1 && /^[^ \t]/ {print; exit}' | sed 's/\.$//')
cat <<EOT
.TH $(echo "$name" | tr a-z A-Z) 1 "" "Breakshot $version" "User Commands"
.SH NAME
$name \\- $(printf '%s' "$summary" | esc)
.SH SYNOPSIS
.nf
$(printf '%s\n' "$help" | head -n 1 | sed 's/^usage: //' | esc)
.fi
.SH DESCRIPTION
.nf
$(printf '%s\n' "$help" | tail -n +2 | esc)
.fi
EOT
