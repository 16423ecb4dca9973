#pragma once
// Everything a user of opspace's C++ API needs in one include (docs/api.md):
//   Model, Data, compute()                      the operational-space quantities (§3, §5)
//   errors                                      BadInput, Singular, Unsupported
//   orientation representations, task coordinates, singularity measures
//   the data folder                             dataDirectory()

#include <opspace/compute.hpp>
#include <opspace/data.hpp>
#include <opspace/dynamics/orientation_representation.hpp>
#include <opspace/dynamics/singularity_measures.hpp>
#include <opspace/dynamics/numeric_singularities.hpp>
#include <opspace/dynamics/task_coordinates.hpp>
#include <opspace/errors.hpp>
#include <opspace/io/data_directory.hpp>
#include <opspace/model.hpp>
