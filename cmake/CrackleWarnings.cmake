# A warnings target every crackle library links; CI sets CRACKLE_WERROR=ON.
add_library(crackle_warnings INTERFACE)
target_compile_options(crackle_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(CRACKLE_WERROR)
  target_compile_options(crackle_warnings INTERFACE -Werror)
endif()
# Determinism: no fused multiply-add contraction, so results do not depend on
# whether the compiler chose FMA for one expression and not another.
add_library(crackle_fp INTERFACE)
target_compile_options(crackle_fp INTERFACE -ffp-contract=off)
if(CRACKLE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
