# Hardware abstraction: hal/include holds the interfaces (CanBus, Clock) every platform implements; each
# platform directory builds its implementations. Host builds only (the firmware boards bring their own).
add_library(softjoint_hal INTERFACE)
target_include_directories(softjoint_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softjoint_hal INTERFACE softjoint_core)

if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_subdirectory(linux)
endif()
