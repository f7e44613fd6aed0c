# The aided-PVT library. Knows nothing about LCM: the bus adapters live in node/ and sensors/.
set(APVT_CORE_SOURCES
  src/gnss_time.cpp
  src/gnss_types.cpp
  src/rinex.cpp
  src/ephemeris.cpp
  src/sp3.cpp
  src/corrections.cpp
  src/spp.cpp
  src/geodesy.cpp
  src/config.cpp
  src/engine.cpp
  src/scenario.cpp
  src/api.cpp
  src/clock.cpp
  src/baro.cpp
  src/smoothing.cpp
  src/displacement.cpp
)
add_library(apvt_core STATIC ${APVT_CORE_SOURCES})
target_include_directories(apvt_core
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>)
target_include_directories(apvt_core SYSTEM PUBLIC ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(apvt_core PUBLIC Eigen3::Eigen ${GeographicLib_LIBRARIES} ZLIB::ZLIB)

add_executable(apvt-solve tools/apvt_solve.cpp)
target_link_libraries(apvt-solve PRIVATE apvt_core)

add_executable(apvt-score tools/apvt_score.cpp)
target_link_libraries(apvt-score PRIVATE apvt_core)

add_executable(apvt-orbit-check tools/apvt_orbit_check.cpp)
target_link_libraries(apvt-orbit-check PRIVATE apvt_core)

add_executable(apvt-baro tools/apvt_baro.cpp)
target_link_libraries(apvt-baro PRIVATE apvt_core)

add_executable(apvt-clock tools/apvt_clock.cpp)
target_link_libraries(apvt-clock PRIVATE apvt_core)

add_executable(apvt-report tools/apvt_report.cpp)
target_link_libraries(apvt-report PRIVATE apvt_core)

# libapvt: the C API (include/apvt/apvt.h) for receivers built outside this tree, shared and
# static, from the objects of apvt_core (nothing is compiled twice). The shared library
# exports the apvt_* symbols only (lib/apvt.map). Installed with a CMake package
# (find_package(apvt): apvt::apvt, apvt::apvt_static) and a pkg-config file (apvt.pc).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
add_library(apvt SHARED $<TARGET_OBJECTS:apvt_core>)
add_library(apvt_static STATIC $<TARGET_OBJECTS:apvt_core>)
foreach(lib apvt apvt_static)
  target_include_directories(${lib} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${lib} PRIVATE ${GeographicLib_LIBRARIES} ZLIB::ZLIB)
  set_target_properties(${lib} PROPERTIES OUTPUT_NAME apvt LINKER_LANGUAGE CXX
    PUBLIC_HEADER include/apvt/apvt.h)
endforeach()
set_target_properties(apvt PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lib/apvt.map)
target_link_options(apvt PRIVATE -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/lib/apvt.map
  -Wl,--no-undefined)
# Its consumers may be C programs: the C++ runtime must come along with the archive.
target_link_libraries(apvt_static PRIVATE stdc++ m)
add_library(apvt::apvt ALIAS apvt)
add_library(apvt::apvt_static ALIAS apvt_static)

install(TARGETS apvt apvt_static EXPORT apvtTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  PUBLIC_HEADER DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/apvt)
install(EXPORT apvtTargets NAMESPACE apvt:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/apvt)
configure_package_config_file(lib/apvtConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/apvtConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/apvt)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/apvtConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/apvtConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/apvtConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/apvt)
configure_file(lib/apvt.pc.in ${CMAKE_CURRENT_BINARY_DIR}/apvt.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/apvt.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
install(TARGETS apvt-solve apvt-score apvt-orbit-check apvt-baro apvt-clock apvt-report
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
