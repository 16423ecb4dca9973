# toolkit: the robot model (URDF -> Simbody), the operational-space quantities, control and
# simulation. Public headers: <opspace/{model,dynamics,control,sim,io}/...>; headers under a
# detail/ folder are internal and are not installed.

# P2: the SUNDIALS solvers live in their own shared library, linked against the static
# SUNDIALS archives (listed before Simbody) with --exclude-libs,ALL and -Bsymbolic. Every
# SUNDIALS symbol it uses is then resolved and hidden inside it at its own link time, so no
# executable's link order can bind N_VNew_Serial & co. to libSimTKmath's bundled copy (a
# static toolkit would leave that to each executable's link line, and CMake may order the
# archives after Simbody: a crash inside CVodeInit).
# It also holds what needs a shared object of its own: the data-folder lookup (relative to this
# library, opspace/io/data_directory) and the error hierarchy every opspace library throws.
add_library(opspace_integrators SHARED opspace/sim/integrator.cpp opspace/io/data_directory.cpp opspace/errors.cpp)
add_library(opspace::integrators ALIAS opspace_integrators)
set_target_properties(opspace_integrators PROPERTIES EXPORT_NAME integrators
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_include_directories(opspace_integrators PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(opspace_integrators PRIVATE opspace_sundials PUBLIC Eigen3::Eigen opspace_simbody
  PRIVATE $<BUILD_INTERFACE:opspace_compile_options> ${CMAKE_DL_LIBS})
target_link_options(opspace_integrators PRIVATE "LINKER:-Bsymbolic")
# Every symbol resolved at link time, except in a sanitizer build (.ci/sanitize), where the
# sanitizer runtime comes with the executable.
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  target_link_options(opspace_integrators PRIVATE "LINKER:--no-undefined")
endif()

add_library(opspace_toolkit
  opspace/model.cpp
  opspace/compute.cpp
  opspace/model/model_error.cpp
  opspace/model/urdf_outline.cpp
  opspace/model/robot_model.cpp
  opspace/model/urdf_compose.cpp
  opspace/model/macro_mini.cpp
  opspace/model/multi_arm.cpp
  opspace/model/random_chain.cpp
  opspace/dynamics/operational_point.cpp
  opspace/dynamics/regularized_inverse.cpp
  opspace/dynamics/joint_space_dynamics.cpp
  opspace/dynamics/task_jacobian.cpp
  opspace/dynamics/kinematic_tree.cpp
  opspace/dynamics/operational_space_kernel.cpp
  opspace/dynamics/detail/kernel_dense_algebra.cpp
  opspace/dynamics/detail/small_symmetric_eigenvalues.cpp
  opspace/dynamics/detail/small_singular_values.cpp
  opspace/dynamics/operational_space_model.cpp
  opspace/dynamics/orientation_representation.cpp
  opspace/dynamics/task_coordinates.cpp
  opspace/dynamics/singularity_measures.cpp
  opspace/dynamics/numeric_singularities.cpp
  opspace/dynamics/inverse_kinematics.cpp
  opspace/dynamics/augmented_object_model.cpp
  opspace/io/number_list.cpp
  opspace/io/progress.cpp
  opspace/io/csv_writer.cpp
  opspace/control/motion_force.cpp
  opspace/control/operational_space_controller.cpp
  opspace/control/task_hierarchy.cpp
  opspace/control/singularity_control.cpp
  opspace/control/dextrous_coordination.cpp
  opspace/control/force_distribution.cpp
  opspace/control/augmented_object_controller.cpp
  opspace/control/controller.cpp
  opspace/sim/simulation.cpp
  opspace/sim/contact.cpp
  opspace/sim/trajectory_recorder.cpp
)
add_library(opspace::toolkit ALIAS opspace_toolkit)
set_target_properties(opspace_toolkit PROPERTIES EXPORT_NAME toolkit POSITION_INDEPENDENT_CODE ON)
target_include_directories(opspace_toolkit PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(opspace_toolkit
  PUBLIC opspace_integrators Eigen3::Eigen opspace_simbody
  PRIVATE $<BUILD_INTERFACE:opspace_compile_options> nlohmann_json::nlohmann_json urdfdom::urdfdom_model
          console_bridge::console_bridge tinyxml2::tinyxml2)

opspace_install_headers(${CMAKE_CURRENT_SOURCE_DIR}/opspace)
install(TARGETS opspace_integrators opspace_toolkit EXPORT opspaceTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
