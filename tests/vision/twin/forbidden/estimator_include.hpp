// Not compiled: the fixture of twin_include_check_fails, a twin file that includes an estimator
// header. The include check must reject it (the test expects it to fail).
#pragma once

#include "vision/rectify.hpp"
