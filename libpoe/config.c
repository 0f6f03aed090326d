/* The build configuration compiled into the library. */
#include "poe/config.h"
#include "poe/status.h"

poe_status poe_config_check(int max_joints, int real_size)
{
    return max_joints == POE_MAX_JOINTS && real_size == (int)sizeof(poe_real) ? POE_OK
                                                                              : POE_ERR_ARGUMENT;
}
