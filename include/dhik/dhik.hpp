#pragma once
/// dhik: exact, fast inverse kinematics for serial manipulators from their D-H table.
#include "dhik/analytic.hpp"
#include "dhik/batch.hpp"
#include "dhik/error.hpp"
#include "dhik/geometry.hpp"
#include "dhik/ik.hpp"
#include "dhik/io.hpp"
#include "dhik/kinematics.hpp"
#include "dhik/paper.hpp"
#include "dhik/pose.hpp"
#include "dhik/random.hpp"
#include "dhik/robot.hpp"
#include "dhik/targets.hpp"
