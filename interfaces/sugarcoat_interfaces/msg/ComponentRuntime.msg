# One component of a running system as its launcher sees it (an element of SystemState).
string name
string host
# unconfigured | inactive | active | finalized | a transition state | unknown | down
string lifecycle_state
# healthy | algorithm_fail | component_fail | system_fail | general_fail | unknown
string health
# the text of its last status message (at most 512 characters)
string health_message
uint32 restarts
# the process running it (the launcher's pid in threads mode); 0 while it is not running
int32 pid
# supervisor phase: new | starting | running | restarting | stopping | exited | gave_up | stopped
string phase
# seconds since its last status message; -1 when none was ever seen
float64 heartbeat_age
# exceptions that escaped its callbacks (threads mode)
uint32 errors
# its node's fully qualified name (/front/battery); empty when unknown
string node
