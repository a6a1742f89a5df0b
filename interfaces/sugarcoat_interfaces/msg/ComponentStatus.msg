# Health status of a Sugarcoat component, published on <node>/status.
uint8 HEALTHY=0
uint8 FAILURE_ALGORITHM_LEVEL=1
uint8 FAILURE_COMPONENT_LEVEL=2
uint8 FAILURE_SYSTEM_LEVEL=3
uint8 GENERAL_FAILURE=4

uint8 status
string msg
string[] src_topics
string[] src_components
string[] src_algorithms
# lifecycle state id of the node (lifecycle_msgs/State), so one topic tells both
uint8 lifecycle_state
# the process publishing it (a launcher trusts the status of the processes it started only)
int32 pid
