# Firmware images: ELF + BIN + HEX per image and a size report on every build.
#
#   softjoint_add_firmware_image(NAME name BOARD board SOURCES a.cpp ... [LIBS lib ...] [STACK_BYTES n])
#
# links the sources with the board's start-up (the object library softjoint_board_<board>) and LIBS, and puts
#   ${CMAKE_BINARY_DIR}/images/<name>.elf, .bin, .hex, .map and .size.json
# (.size.json: {"flash_bytes", "ram_bytes" (static: .data + .bss), "stack_reserve_bytes"}). The size report line is
# printed by the custom target <name>_size, which is part of ALL and runs on every build, not only after a relink.
# STACK_BYTES overrides the board's stack reserve.
#
# Run as a script (cmake -DELF=.. -DSIZE=.. -DNAME=.. -P SoftjointFirmware.cmake) it prints the report.

function(softjoint_add_firmware_image)
  cmake_parse_arguments(F "" "NAME;BOARD;STACK_BYTES" "SOURCES;LIBS" ${ARGN})
  set(board_target softjoint_board_${F_BOARD})
  if(NOT TARGET ${board_target})
    message(FATAL_ERROR "softjoint_add_firmware_image(${F_NAME}): unknown board '${F_BOARD}' (no ${board_target})")
  endif()
  set(out_dir ${CMAKE_BINARY_DIR}/images)
  add_executable(${F_NAME} ${F_SOURCES})
  set_target_properties(${F_NAME} PROPERTIES SUFFIX ".elf" RUNTIME_OUTPUT_DIRECTORY ${out_dir})
  target_link_libraries(${F_NAME} PRIVATE ${board_target} ${F_LIBS})
  target_link_options(${F_NAME} PRIVATE -Wl,-Map=${out_dir}/${F_NAME}.map)
  if(F_STACK_BYTES)
    target_link_options(${F_NAME} PRIVATE -Wl,--defsym=__stack_size=${F_STACK_BYTES})
  endif()
  get_target_property(scripts ${board_target} SOFTJOINT_LINKER_SCRIPTS)
  set_property(TARGET ${F_NAME} APPEND PROPERTY LINK_DEPENDS ${scripts})
  softjoint_project_warnings(${F_NAME})
  add_custom_command(TARGET ${F_NAME} POST_BUILD
    COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${F_NAME}> ${out_dir}/${F_NAME}.bin
    COMMAND ${CMAKE_OBJCOPY} -O ihex $<TARGET_FILE:${F_NAME}> ${out_dir}/${F_NAME}.hex
    VERBATIM)
  add_custom_target(${F_NAME}_size ALL
    COMMAND ${CMAKE_COMMAND} -DELF=$<TARGET_FILE:${F_NAME}> -DSIZE=${CMAKE_SIZE} -DNAME=${F_NAME}
            -DBOARD=${F_BOARD} -DJSON=${out_dir}/${F_NAME}.size.json -P ${CMAKE_CURRENT_FUNCTION_LIST_FILE}
    DEPENDS ${F_NAME}
    COMMENT "Size of ${F_NAME}"
    VERBATIM)
endfunction()

if(CMAKE_SCRIPT_MODE_FILE AND DEFINED ELF)
  # Sections by name: what the image costs in flash (everything loaded from it) and in RAM.
  execute_process(COMMAND ${SIZE} -A -d ${ELF} OUTPUT_VARIABLE table RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${SIZE} failed on ${ELF}")
  endif()
  set(flash 0)
  set(ram 0)
  set(stack 0)
  string(REPLACE "\n" ";" lines "${table}")
  foreach(line IN LISTS lines)
    if(line MATCHES "^(\\.[A-Za-z0-9_.]+)[ \t]+([0-9]+)[ \t]+([0-9]+)")
      set(section ${CMAKE_MATCH_1})
      set(bytes ${CMAKE_MATCH_2})
      if(section MATCHES "^\\.(isr_vector|text|rodata|ARM\\.extab|ARM\\.exidx|init_array|preinit_array)$")
        math(EXPR flash "${flash} + ${bytes}")
      elseif(section STREQUAL ".data")
        math(EXPR flash "${flash} + ${bytes}")
        math(EXPR ram "${ram} + ${bytes}")
      elseif(section MATCHES "^\\.(bss|noinit|ccmram)$")
        math(EXPR ram "${ram} + ${bytes}")
      elseif(section STREQUAL ".stack")
        set(stack ${bytes})
      endif()
    endif()
  endforeach()
  message(STATUS "size ${NAME} (${BOARD}): flash ${flash} B, static RAM ${ram} B, stack reserve ${stack} B")
  if(DEFINED JSON)
    file(WRITE ${JSON}
         "{\"image\": \"${NAME}\", \"board\": \"${BOARD}\", \"flash_bytes\": ${flash}, \"ram_bytes\": ${ram}, "
         "\"stack_reserve_bytes\": ${stack}}\n")
  endif()
endif()
