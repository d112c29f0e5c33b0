# The crack events (broken parallel bonds) of one stretch of cycles, in the order they happened: the lab
# publishes one array per worker step (<= 100 DEM cycles) that broke bonds, so a burst of thousands of breaks
# after the peak is a few messages, not thousands (rosbag record's subscriber queue holds 100 messages).
std_msgs/Header header   # stamp: when published; frame_id as the events'
CrackEvent[] events      # seq_no continuous across arrays within a test
