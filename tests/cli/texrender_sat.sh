# texrender --compare with the summed-area table methods beside the MIP ones: the report has
# their error, time and table, the table is built only when asked for, the errors are sane.
. "$(dirname "$0")/../lib/common.sh"

json() { python3 -c "import json,sys; j=json.load(open('$1')); m={e['method']: e for e in j['methods']}; print($2)"; }

# The tilted brick plane, five methods (one tool start: many checks).
expect_status 0 texrender --compare nearest,trilinear,ewa,sat,sat-tent --angle 70 --size 96x64 --strata 6 --sweep-frames 2 \
  --sweep-strata 2 --repeat 1 --report "$T/r.json" --markdown "$T/r.md" -o "$T/side.png"
for m in sat sat-tent; do
  for k in render_s lookups_per_s rmse psnr_db max_abs popping table_build_s table_mib; do
    [ "$(json "$T/r.json" "'$k' in m['$m'] and m['$m']['$k'] is not None")" = True ] && ok || fail "$m lacks $k"
  done
  [ "$(json "$T/r.json" "int(m['$m']['render_s'] > 0 and m['$m']['table_mib'] > 0 and m['$m']['rmse'] > 0)")" = 1 ] \
    && ok || fail "$m: no time, table or error"
  # A filter over the footprint: far better than no filtering at all.
  [ "$(json "$T/r.json" "int(m['$m']['rmse'] < 0.8 * m['nearest']['rmse'])")" = 1 ] && ok || fail "$m not better than nearest"
  grep -q "| $m |" "$T/r.md" && ok || fail "markdown lacks $m"
done
[ "$(json "$T/r.json" "int('table_build_s' in m['trilinear'])")" = 0 ] && ok || fail "trilinear reports a table"

# One sat method alone, from a plain image file (periodic wrap read from the option).
oiiotool --pattern checker:width=4:height=4 64x48 3 -d half -o "$T/check.exr"
expect_status 0 texrender "$T/check.exr" --wrap periodic --method sat --size 48x32 -o "$T/sat.exr"
[ "$(nonfinite_count "$T/sat.exr")" = 0 ] && ok || fail "NaN in the sat render"
expect_status 0 texrender --angle 89.99 --size 32x24 --method sat-tent -o "$T/sliver.exr"  # nearly edge-on
[ "$(nonfinite_count "$T/sliver.exr")" = 0 ] && ok || fail "NaN in the sliver"
expect_status 2 texrender "$T/check.exr" --wrap mirror --method sat-tent --size 8x8 -o "$T/x.png"
expect_stderr "mirror"
expect_status 0 texrender --help
grep -q "sat-tent" "$T/stdout" && ok || fail "--help lacks the sat methods"

finish
