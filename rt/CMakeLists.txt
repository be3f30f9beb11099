# libsarrt.a: the device runtime. No heap after init, no exceptions, no RTTI.
file(GLOB SARRT_RT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(sarrt STATIC ${SARRT_RT_SOURCES})
target_include_directories(sarrt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sarrt PUBLIC Eigen3::Eigen)
# Eigen: never vectorize (bit-exact across targets), never allocate.
target_compile_definitions(sarrt PUBLIC EIGEN_DONT_VECTORIZE EIGEN_MPL2_ONLY)
if(SARRT_PROFILE STREQUAL "cortex_m7")
  target_compile_definitions(sarrt PUBLIC SARRT_PROFILE_CORTEX_M7=1)
endif()
target_compile_options(sarrt PRIVATE
  $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>
  -Wall -Wextra -Werror -Wconversion -Wdouble-promotion -Wshadow)
