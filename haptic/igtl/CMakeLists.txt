# OpenIGTLink server and device (Debian: libopenigtlink-dev; its config is /usr/lib/openigtlink).
# Debian's config defines variables only: wrap them in one target (GLOBAL: the tests link it too).
find_package(OpenIGTLink REQUIRED)
if(NOT TARGET OpenIGTLink::OpenIGTLink)
  add_library(OpenIGTLink::OpenIGTLink INTERFACE IMPORTED GLOBAL)
  target_include_directories(OpenIGTLink::OpenIGTLink SYSTEM INTERFACE ${OpenIGTLink_INCLUDE_DIRS})
  target_link_directories(OpenIGTLink::OpenIGTLink INTERFACE ${OpenIGTLink_LIBRARY_DIRS})
  target_link_libraries(OpenIGTLink::OpenIGTLink INTERFACE ${OpenIGTLink_LIBRARIES})
endif()

beatsim_module(igtl
  SOURCES server.cpp igtl_device.cpp session_feed.cpp
  PUBLIC_DEPS beatsim::haptic Eigen3::Eigen Threads::Threads
  PRIVATE_DEPS OpenIGTLink::OpenIGTLink)
