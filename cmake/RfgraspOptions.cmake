# Compiler warnings, sanitizers and ccache for every rfgrasp target.

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  message(STATUS "rfgrasp: using ccache at ${CCACHE_PROGRAM}")
endif()

if(RFGRASP_ASAN AND RFGRASP_TSAN)
  message(FATAL_ERROR "RFGRASP_ASAN and RFGRASP_TSAN cannot be combined; enable one of them")
endif()

add_library(rfgrasp_build_flags INTERFACE)
target_compile_options(rfgrasp_build_flags INTERFACE -Wall -Wextra -Wshadow -Wnon-virtual-dtor
                                                     -Wpedantic)
if(RFGRASP_WERROR)
  target_compile_options(rfgrasp_build_flags INTERFACE -Werror)
endif()
if(RFGRASP_ASAN)
  target_compile_options(rfgrasp_build_flags INTERFACE -fsanitize=address,undefined
                                                       -fno-omit-frame-pointer)
  target_link_options(rfgrasp_build_flags INTERFACE -fsanitize=address,undefined)
endif()
if(RFGRASP_TSAN)
  target_compile_options(rfgrasp_build_flags INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(rfgrasp_build_flags INTERFACE -fsanitize=thread)
endif()
