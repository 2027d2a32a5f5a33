# sim/: the session simulator (tool models, their sounds, a robot's recorded session). Tests, the
# demo and `actuate-cli simulate` use it; the method in model/ never does. Depends on model/.
file(GLOB ACTUATE_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(actuate_sim STATIC ${ACTUATE_SIM_SOURCES})
target_link_libraries(actuate_sim PUBLIC actuate_model PRIVATE actuate_warnings)
