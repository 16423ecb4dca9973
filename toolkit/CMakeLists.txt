# toolkit: the robot model (URDF -> Simbody) and the operational-space quantities.
add_library(opspace_toolkit
  model/model_error.cpp
  model/urdf_outline.cpp
  model/robot_model.cpp
  opspace/operational_point.cpp
  opspace/joint_space_dynamics.cpp
  opspace/task_jacobian.cpp
  opspace/operational_space_model.cpp
  opspace/orientation_representation.cpp
  opspace/task_coordinates.cpp
  io/number_list.cpp
  sim/integrator.cpp
  sim/controller.cpp
  sim/simulation.cpp
)
add_library(opspace::toolkit ALIAS opspace_toolkit)
target_include_directories(opspace_toolkit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# P2: the static SUNDIALS libraries come before Simbody on every link line.
target_link_libraries(opspace_toolkit
  PRIVATE opspace_sundials
  PUBLIC Eigen3::Eigen opspace_simbody nlohmann_json::nlohmann_json
  PRIVATE opspace_compile_options urdfdom::urdfdom_model console_bridge::console_bridge
          tinyxml2::tinyxml2)
