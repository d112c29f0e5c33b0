# The progress of a campaign (scripts/run_campaign.py), latched on /campaign_progress: a subscriber that comes
# late gets the last state, and the last message (state done or failed) stays while the master runs.
std_msgs/Header header
string state              # running, done, failed (cases that failed), cancelled
uint32 total              # cases in the campaign
uint32 done               # cases finished (results written)
uint32 failed
uint32 skipped            # already done before this run (resume)
float64 elapsed           # [s]
float64 eta               # [s] (-1: not known yet)
string current            # the case running now ('' when none)
string output_dir
string json               # the same as JSON (tools)
