# Sourced by bench/embedded.sh and bench/profile.sh: links bench/minimal_app.c against a
# libalsm.a, as a firmware would (--gc-sections), so that both count the same flash.
#
#   link_minimal_app <rust target> <ALSM_ARITHMETIC_F32|_FIXED> <libalsm.a> <output> [gcc args...]
link_minimal_app() {
  local rust="$1" arith="$2" lib="$3" output="$4"
  shift 4
  local flags=(-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16)
  [[ $rust == thumbv6m* ]] && flags=(-mcpu=cortex-m0 -mthumb -mfloat-abi=soft)
  arm-none-eabi-gcc "${flags[@]}" -std=c99 -O2 -Wall -Wextra -Werror -ffreestanding \
    -ffunction-sections -fdata-sections -nostdlib -Wl,--gc-sections -Wl,-z,noexecstack -Wl,-e,entry \
    -DMIN_ARITHMETIC="$arith" -I"$root/include" "$root/bench/minimal_app.c" "$lib" -lgcc "$@" \
    -o "$output"
}
