# The built-in live page (view/web) in headless Chromium, driven over the DevTools
# protocol by Python (python3-websockets, python3-protobuf, python3-matplotlib, Debian's
# chromium). Label "browser"; each test exits 77 (skipped) when no chromium binary is
# found (set CHROMIUM=/path/to/chrome to choose one).
find_program(VTP_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT VTP_PYTHON3)
  find_program(VTP_PYTHON3 NAMES python3 REQUIRED)
endif()

# protobuf.js decodes what python3-protobuf encodes (every field type, by descriptor).
add_test(NAME view_page_protobuf_js
         COMMAND ${VTP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/protobuf_test.py)

# The page served by `vtpipe run GRAPH --view 127.0.0.1:PORT`: the heatmap's hottest
# cell where the simulator's ContactTruth is, a force trace, no JavaScript error.
# A sphere on a 16x16 array (tactile_16x16, real-time clock) ...
add_test(NAME view_page_tactile
         COMMAND ${VTP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/page_test.py
                 --vtpipe $<TARGET_FILE:vtpipe>
                 --graph ${PROJECT_SOURCE_DIR}/graphs/tactile_16x16.yaml
                 --out ${CMAKE_CURRENT_BINARY_DIR}/view_page_tactile.png)
# ... and the closed-loop manipulation (two pads, line contacts, gripper commands and
# phases, camera and markers) on its simulated clock (with clock=realtime its camera
# stage failed on this machine: "edge camera.frames->marker.frames is full").
add_test(NAME view_page_manipulation
         COMMAND ${VTP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/page_test.py
                 --vtpipe $<TARGET_FILE:vtpipe>
                 --graph ${PROJECT_SOURCE_DIR}/graphs/seed_visuotactile_manipulation.yaml
                 --run-arg=--set
                 --run-arg=record.path=${CMAKE_CURRENT_BINARY_DIR}/view_page_manipulation.vtlog
                 --out ${CMAKE_CURRENT_BINARY_DIR}/view_page_manipulation.png)

set_tests_properties(view_page_protobuf_js view_page_tactile view_page_manipulation PROPERTIES
  LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 180 PROCESSORS 2
  ENVIRONMENT "MPLBACKEND=Agg")
