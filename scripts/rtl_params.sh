# Sourced by scripts/synth.sh and scripts/synth-ice40.sh: checks NAME=VALUE overrides of the top's
# parameters (chparam's own error for a misspelt name is terse) into `order` (first-seen names)
# and `value` (last value wins).
#   rtl_params SCRIPT TOP NAME=VALUE ...
rtl_params() {
  local script=$1 top=$2 p name val
  shift 2
  declare -gA value=()
  order=()
  for p in "$@"; do
    name=${p%%=*}
    val=${p#*=}
    if [ "$name" = "$p" ] || ! [[ "$val" =~ ^-?[0-9]+$ ]]; then
      echo "$script: --param wants NAME=INTEGER, got '$p'" >&2
      exit 2
    fi
    if ! grep -Eq "^\s*parameter\s+int\s+$name\s*=" "rtl/$top.sv"; then
      echo "$script: $top has no parameter $name" >&2
      exit 2
    fi
    [ -n "${value[$name]+set}" ] || order+=("$name")
    value[$name]=$val
  done
}
