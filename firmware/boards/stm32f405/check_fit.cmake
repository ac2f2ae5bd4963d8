# Does an stm32f405 image fit the chip, and the issue's budget? Run as a script after the link:
#   cmake -DELF=<image.elf> -DSIZE=<arm-none-eabi-size> -DJSON=<out.fit.json> -P check_fit.cmake
# Sections are summed by where they live (address ranges of stm32f405_memory.ld): flash (everything loaded from
# it, including the .data image), SRAM, CCM. Writes {"fits_chip", "meets_budget", the byte counts and limits}
# and prints one line. It never fails the build (the linker already refuses an image that overflows a region);
# ./softjoint flash refuses an image whose .fit.json says it does not fit.
execute_process(COMMAND ${SIZE} -A -d ${ELF} OUTPUT_VARIABLE table RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${SIZE} failed on ${ELF}")
endif()
set(flash 0)
set(sram 0)
set(ccm 0)
string(REPLACE "\n" ";" lines "${table}")
foreach(line IN LISTS lines)
  if(line MATCHES "^(\\.[A-Za-z0-9_.]+)[ \t]+([0-9]+)[ \t]+([0-9]+)")
    set(name ${CMAKE_MATCH_1})
    set(bytes ${CMAKE_MATCH_2})
    set(addr ${CMAKE_MATCH_3})
    if(addr GREATER_EQUAL 134217728 AND addr LESS 135266304)      # 0x08000000 .. +1 MiB
      math(EXPR flash "${flash} + ${bytes}")
    elseif(addr GREATER_EQUAL 536870912 AND addr LESS 537001984)  # 0x20000000 .. +128 KiB
      math(EXPR sram "${sram} + ${bytes}")
      if(name STREQUAL ".data")
        math(EXPR flash "${flash} + ${bytes}")
      endif()
    elseif(addr GREATER_EQUAL 268435456 AND addr LESS 268500992)  # 0x10000000 .. +64 KiB
      math(EXPR ccm "${ccm} + ${bytes}")
    endif()
  endif()
endforeach()
set(flash_limit 917504)   # 896 KiB: sector 11 is the parameter store
set(sram_limit 131072)
set(ccm_limit 65536)
set(budget_flash 98304)   # issue 6: flash <= 96 KiB
set(budget_ram 32768)     # issue 6: static RAM + stack <= 32 KiB
math(EXPR ram_total "${sram} + ${ccm}")
if(flash LESS_EQUAL flash_limit AND sram LESS_EQUAL sram_limit AND ccm LESS_EQUAL ccm_limit)
  set(fits true)
else()
  set(fits false)
endif()
if(fits AND flash LESS_EQUAL budget_flash AND ram_total LESS_EQUAL budget_ram)
  set(budget true)
else()
  set(budget false)
endif()
get_filename_component(name ${ELF} NAME_WE)
if(fits)
  message(STATUS "fit ${name}: fits the STM32F405 (flash ${flash} B, SRAM ${sram} B, CCM ${ccm} B); issue budget "
                 "(flash <= ${budget_flash}, RAM + stack <= ${budget_ram}): ${budget}")
else()
  message(WARNING "fit ${name}: DOES NOT FIT the STM32F405: flash ${flash}/${flash_limit} B, SRAM ${sram}/${sram_limit} B, "
                  "CCM ${ccm}/${ccm_limit} B. Not flashable until it does.")
endif()
file(WRITE ${JSON}
     "{\"image\": \"${name}\", \"fits_chip\": ${fits}, \"meets_budget\": ${budget}, \"flash_bytes\": ${flash}, "
     "\"sram_bytes\": ${sram}, \"ccm_bytes\": ${ccm}, \"flash_limit\": ${flash_limit}, \"sram_limit\": ${sram_limit}, "
     "\"ccm_limit\": ${ccm_limit}, \"budget_flash_bytes\": ${budget_flash}, \"budget_ram_bytes\": ${budget_ram}}\n")
