cmake_minimum_required(VERSION 3.25)
project(vtpipe VERSION 0.1.0 DESCRIPTION "Visuo-tactile dataflow pipeline" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(VTP_BUILD_TESTS "Build the tests" ON)
option(VTP_BUILD_BENCH "Build the benchmarks" ON)
set(VTP_SANITIZE "" CACHE STRING "Sanitizers, e.g. address,undefined or thread")

find_program(VTP_CCACHE ccache)
if(VTP_CCACHE)
  # Paths relative to the checkout, and the build directory out of the hash of builds with
  # debug info (the sanitizer builds), so another clone of the tree (CI's) hits the cache.
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}
                                  CCACHE_NOHASHDIR=1 ${VTP_CCACHE})
endif()

include(cmake/VtpTargets.cmake)

find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Protobuf REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Header-only; every JSON the tree writes goes through it. Linked privately (in the
# build tree only), so the installed package does not depend on it.
find_package(nlohmann_json 3 REQUIRED)

# The layers, bottom first: a folder may use only the folders listed before it
# (docs/design.md). Each library's include path holds nothing else, and
# .ci/check_layering checks the sources against the same order.
add_subdirectory(pipeline)              # the runtime: rings, stages, graph, executor
add_subdirectory(record)                # the .vtlog format (protobuf only)
add_subdirectory(dds)                   # the Fast DDS bridge; dds/ros2: ROS 2 types
add_subdirectory(view)                  # the live view: Foxglove WebSocket + HTTP server
add_subdirectory(stages/tactile)        # calibration, contact features, shear/slip, optical
add_subdirectory(stages/sim)            # the tactile and optical sensor simulators
add_subdirectory(stages/io)             # FrameSink, ContactSink
add_subdirectory(stages/serial)         # SerialTactile: the device-clock estimator
add_subdirectory(stages/vision)         # camera sources, camera model, pooled images
add_subdirectory(stages/fusion)         # feature PID, tactile servo, twist fusion
add_subdirectory(stages/marker)         # fiducial markers: detection, pose, tracking
add_subdirectory(stages/ssd)            # the SSD template tracker
add_subdirectory(stages/supervisor)     # the grasp phase machine
add_subdirectory(stages/visual_servo)   # VisualServo, PointCloud
add_subdirectory(stages/image_servo)    # the image-based visual servo
add_subdirectory(stages/plant)          # the closed-loop plant
add_subdirectory(stages/camera_sim)     # CameraSim and the plant's camera
add_subdirectory(schemas)               # protobuf schemas and the payloads' conversions
add_subdirectory(wire)                  # the wire-type registry: payload <-> bytes
add_subdirectory(stages/record)         # Record, Replay and the `record:` section
add_subdirectory(stages/dds)            # DdsPublish, DdsSubscribe and the `publish:` section
add_subdirectory(stages/view)           # View, the `view:` section, payloads as Foxglove messages
add_subdirectory(stages)                # vtp::stages: the built-in catalog of every kind
add_subdirectory(apps)                  # the plot tool and the vtpipe command

if(VTP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
add_subdirectory(python)                # the pure-Python reader: install, pytest suite
if(VTP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  find_package(Boost REQUIRED)
  add_subdirectory(bench)
endif()

include(cmake/VtpInstall.cmake)
