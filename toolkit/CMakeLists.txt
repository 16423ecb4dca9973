# P2: the SUNDIALS solvers live in their own shared library, linked against the static
# SUNDIALS archives (listed before Simbody) with --exclude-libs,ALL and -Bsymbolic. Every
# SUNDIALS symbol it uses is then resolved and hidden inside it at its own link time, so no
# executable's link order can bind N_VNew_Serial & co. to libSimTKmath's bundled copy (a
# static toolkit would leave that to each executable's link line, and CMake may order the
# archives after Simbody: a crash inside CVodeInit).
add_library(opspace_integrators SHARED sim/integrator.cpp)
target_include_directories(opspace_integrators PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(opspace_integrators PRIVATE opspace_sundials PUBLIC Eigen3::Eigen opspace_simbody
  PRIVATE opspace_compile_options)
target_link_options(opspace_integrators PRIVATE "LINKER:-Bsymbolic" "LINKER:--no-undefined")

# toolkit: the robot model (URDF -> Simbody) and the operational-space quantities.
add_library(opspace_toolkit
  model/model_error.cpp
  model/urdf_outline.cpp
  model/robot_model.cpp
  model/urdf_perturbation.cpp
  model/urdf_compose.cpp
  model/macro_mini.cpp
  model/multi_arm.cpp
  model/random_chain.cpp
  opspace/operational_point.cpp
  opspace/joint_space_dynamics.cpp
  opspace/task_jacobian.cpp
  opspace/kinematic_tree.cpp
  opspace/operational_space_kernel.cpp
  opspace/model_route.cpp
  opspace/detail/kernel_dense_algebra.cpp
  opspace/operational_space_model.cpp
  opspace/orientation_representation.cpp
  opspace/task_coordinates.cpp
  opspace/singularity_measures.cpp
  opspace/inverse_kinematics.cpp
  opspace/augmented_object_model.cpp
  io/number_list.cpp
  control/motion_force.cpp
  control/operational_space_controller.cpp
  control/task_hierarchy.cpp
  control/singularity_control.cpp
  control/dextrous_coordination.cpp
  control/force_distribution.cpp
  control/augmented_object_controller.cpp
  sim/controller.cpp
  sim/simulation.cpp
  sim/contact.cpp
  sim/trajectory_recorder.cpp
)
add_library(opspace::toolkit ALIAS opspace_toolkit)
target_include_directories(opspace_toolkit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(opspace_toolkit
  PUBLIC opspace_integrators Eigen3::Eigen opspace_simbody nlohmann_json::nlohmann_json
  PRIVATE opspace_compile_options urdfdom::urdfdom_model console_bridge::console_bridge
          tinyxml2::tinyxml2)
