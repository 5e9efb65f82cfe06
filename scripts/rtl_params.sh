# Sourced by scripts/synth.sh, synth-ice40.sh, gate-netlist.sh and asic.sh (from the repository's
# root, where they cd first).
#
# rtl_configurations: the table of rtl/configurations.txt, one configuration a line: its name,
# then its overrides of nlocsm_accel's parameters (the file's two marks left out).
rtl_configurations() {
  awk '!/^#/ && NF { $2 = ""; $3 = ""; print }' rtl/configurations.txt
}

# rtl_configuration SCRIPT NAME: the overrides of configuration NAME in rtl/configurations.txt
# into `params`; an unknown name exits 2 with the known ones.
rtl_configuration() {
  local script=$1 name=$2 table line
  table=$(rtl_configurations)
  line=$(echo "$table" | awk -v n="$name" '$1 == n { print; found = 1 } END { exit !found }') || {
    echo "$script: unknown configuration '$name'; known: $(echo "$table" | awk 'NF { printf "%s ", $1 }')" >&2
    exit 2
  }
  # shellcheck disable=SC2206  # word splitting of the table row is intended
  params=(${line#"$name"})
}

# rtl_params: checks NAME=VALUE overrides of the top's
# parameters (chparam's own error for a misspelt name is terse) into `order` (first-seen names)
# and `value` (last value wins), and sets from them `chparam` (" -set NAME VALUE ..." for Yosys's
# chparam, empty without overrides) and `overrides` (--override NAME=VALUE ... for
# scripts/synth_report.py).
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
  chparam=""
  overrides=()
  for name in "${order[@]+"${order[@]}"}"; do
    chparam+=" -set $name ${value[$name]}"
    overrides+=(--override "$name=${value[$name]}")
  done
}

# rtl_label CONFIG [NAME=VALUE ...]: the run's name, CONFIG or CONFIG+NAME=VALUE+... with the
# --param overrides.
rtl_label() {
  local config=$1
  shift
  if [ $# -eq 0 ]; then
    echo "$config"
  else
    (IFS=+; echo "$config+$*")
  fi
}

# yosys_check SCRIPT LABEL LOG STATUS: after a Yosys run (STATUS its exit status, LOG its -l
# log), exits 1 with the log's errors if the run failed or logged an error (a line starting with
# ERROR), naming the RTL's rule when the top rejected its parameters; returns otherwise.
yosys_check() {
  local script=$1 label=$2 log=$3 status=$4 rule
  [ "$status" != 0 ] || ! grep -q '^ERROR' "$log" || status=1
  [ "$status" != 0 ] || return 0
  echo "$script: Yosys failed ($label); the end of $log:" >&2
  grep -E 'ERROR' "$log" >&2 || tail -20 "$log" >&2
  # The RTL rejects an unsupported configuration by instantiating a missing module whose name
  # states the rule.
  rule=$(grep -o 'Module `\\ERROR_[A-Za-z0-9_]*' "$log" | head -1 | sed 's/.*ERROR_//') || true
  [ -z "$rule" ] || echo "$script: nlocsm_accel rejects these parameters: ${rule//_/ }" >&2
  exit 1
}
