# Board-independent firmware support: semihosting console, allocation-free formatting, C/C++ start-up, stack
# painting. Every board's object library links it; the instruction counter's API is here, its timer per board.
add_library(softjoint_fw_common STATIC
  src/cortex_m_runtime.cpp
  src/memset.cpp
  src/printer.cpp
  src/semihosting.cpp
  src/stack_paint.cpp
  src/text_format.cpp)
set_source_files_properties(src/memset.cpp PROPERTIES COMPILE_OPTIONS -fno-tree-loop-distribute-patterns)
target_include_directories(softjoint_fw_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Board linker scripts INCLUDE softjoint_cortex_m_sections.ld from here.
target_link_options(softjoint_fw_common INTERFACE -L${CMAKE_CURRENT_SOURCE_DIR})
softjoint_project_warnings(softjoint_fw_common)
