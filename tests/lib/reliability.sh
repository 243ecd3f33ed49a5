# Sourced by the reliability tests (bad_inputs, degenerate_sizes, bad_options): the test helper
# H, a fresh scratch folder as the working directory, and $table, the rows file
# ../reliability/NAME.tsv that scripts/reliability-table turns into docs/reliability.md.
H=${PARVO_TEST_BIN:?}/parvo-read-check
tmp=${PARVO_TEST_TMP:?}
rm -rf "$tmp" && mkdir -p "$tmp"
table=$(dirname "$tmp")/reliability/$(basename "$0" .sh).tsv
mkdir -p "$(dirname "$table")" && : >"$table"
cd "$tmp" || exit 1
