# The viewer: model, map transform, options and feeds are plain code (unit tested, no window);
# drawing and the app use Dear ImGui with its GLFW and OpenGL 3 backends, which Debian ships as
# source with libimgui-dev.
birdseye_add_library(birdseye_viewer_model SOURCES map_view.cc model.cc DEPS birdseye_vision birdseye_messages)
birdseye_add_test(viewer/model_test SOURCES model_test.cc DEPS birdseye_viewer_model)

birdseye_add_library(birdseye_viewer_feed
  SOURCES options.cc subscription.cc feed.cc aggregator_feed.cc node_feed.cc replay_feed.cc synthetic_feed.cc
  DEPS birdseye_viewer_model birdseye_util birdseye_net cppzmq
  PRIVATE_DEPS birdseye_record birdseye_wire)
birdseye_add_test(viewer/options_test SOURCES options_test.cc DEPS birdseye_viewer_feed)
birdseye_add_test(viewer/feed_test SOURCES feed_test.cc DEPS birdseye_viewer_feed)

set(IMGUI_BACKENDS /usr/share/doc/libimgui-dev/examples/backends)
find_package(glfw3 REQUIRED)
find_package(OpenGL REQUIRED)
find_path(IMGUI_INCLUDE imgui.h PATH_SUFFIXES imgui REQUIRED)
find_library(IMGUI_LIB imgui REQUIRED)
if(NOT EXISTS ${IMGUI_BACKENDS}/imgui_impl_glfw.cpp)
  message(FATAL_ERROR "libimgui-dev's backends are missing from ${IMGUI_BACKENDS}")
endif()
add_library(birdseye_imgui_backends STATIC ${IMGUI_BACKENDS}/imgui_impl_glfw.cpp ${IMGUI_BACKENDS}/imgui_impl_opengl3.cpp)
target_include_directories(birdseye_imgui_backends PUBLIC ${IMGUI_INCLUDE} ${IMGUI_INCLUDE}/backends)
find_library(STB_LIB stb REQUIRED)
target_link_libraries(birdseye_imgui_backends PUBLIC ${IMGUI_LIB} ${STB_LIB} glfw OpenGL::GL ${CMAKE_DL_LIBS})
target_compile_options(birdseye_imgui_backends PRIVATE -w)

birdseye_add_library(birdseye_viewer SOURCES draw.cc app.cc camera_panel.cc
  DEPS birdseye_viewer_feed birdseye_imgui_backends opencv_core
  PRIVATE_DEPS birdseye_util birdseye_camera_client opencv_imgcodecs opencv_imgproc)
add_executable(birdseye-viewer main.cc)
target_link_libraries(birdseye-viewer PRIVATE birdseye_viewer CLI11::CLI11)
if(BIRDSEYE_BUILD_TOOLS)  # the simulator (sim/, configured after this folder) renders the test frames
  birdseye_add_test(viewer/camera_panel_test SOURCES camera_panel_test.cc DEPS birdseye_viewer birdseye_sim birdseye_vision)
endif()
