# Fuzz targets of the core entry points that take external data (docs/developing.md "Fuzzing").
# Every build: test_fuzz, a gtest that replays the seed corpora (corpus/<target>/) and the
# inputs of crashes found and fixed (regressions/<target>/) through the same target code.
# MONOQUAD_FUZZ=ON (clang, scripts/fuzz.sh): one libFuzzer binary fuzz_<target> per target.
set(fuzz_libs monoquad_attitude monoquad_fusion monoquad_control monoquad_vo monoquad_planning)
foreach(l ${fuzz_libs})
  if(NOT TARGET ${l})
    message(STATUS "monoquad: test_fuzz and the fuzz targets need ${l} (add its module to MONOQUAD_MODULES)")
    return()
  endif()
endforeach()
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
monoquad_add_gtest(test_fuzz SOURCES test_fuzz_replay.cpp ${fuzz_sources} LIBS ${fuzz_libs})

option(MONOQUAD_FUZZ "build the libFuzzer targets (clang; with MONOQUAD_SANITIZE=fuzzer-no-link,...)" OFF)
if(MONOQUAD_FUZZ)
  foreach(src ${fuzz_sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_compile_definitions(${name} PRIVATE MONOQUAD_LIBFUZZER)
    target_link_libraries(${name} ${fuzz_libs})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
