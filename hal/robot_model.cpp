// PLACEHOLDER: replaced by the robot model loader.
#include "hal/robot_model.h"
