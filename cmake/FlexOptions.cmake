# Compiler rules shared by every project target.

# Same floating-point results on every target: no fused multiply-add contraction (x86-64 and the
# M4's soft double would otherwise be allowed to differ), no fast-math.
add_compile_options(-ffp-contract=off)

# Warnings as errors on project code (never on third-party headers, which come as SYSTEM).
function(flex_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror -Wdouble-promotion -Wshadow
                                           -Wnon-virtual-dtor -Wold-style-cast -Wcast-align)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12 reports std::string concatenation at -O3 as overlapping memcpy (GCC bug 105329): a
    # false positive.
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
endfunction()

# The embedded rules for common/ and firmware/, applied on the host as well so that the host
# build proves them too: no exceptions, no RTTI, implicit conversions are warnings (errors).
function(flex_embedded target)
  flex_warnings(${target})
  target_compile_options(${target} PRIVATE -fno-exceptions -fno-rtti -Wconversion
                                           -Wno-sign-conversion)
endfunction()
