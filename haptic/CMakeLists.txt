# The servo core: devices, collision, force rendering, safety, the 1 kHz loop. It depends on fem for
# its LocalModel value only (DESIGN.md); the threads that run a session live in apps/session/.
beatsim_module(haptic
  SOURCES scripted_device.cpp simulated_phantom.cpp surface.cpp collision.cpp collision_paper.cpp
          contact_model.cpp force_renderer.cpp safety.cpp pipeline.cpp servo_loop.cpp
          synthetic_membrane.cpp input_device.cpp
  PUBLIC_DEPS beatsim::fem Eigen3::Eigen Threads::Threads)
add_subdirectory(igtl)
