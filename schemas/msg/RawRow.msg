# miracle_msgs/msg/RawRow: one kept row of a DeFINE player_movement_T<ttt>.csv, as its original text.
# The rosbag2 twin of the MCAP channel /participant/raw (JSON Schema miracle.RawRow). The value of the
# `time` column is rebased to seconds since the episode start; every other value is the original text.
std_msgs/Header header  # stamp: time since the episode start; frame_id: room
uint32 row_index        # 0-based index of the data line in the source file (header not counted)
string[] columns        # column names, as in the file's header
string[] values         # one text value per column, same order as columns
string[] repaired       # repair reasons applied to this row (see docs/FORMAT.md), sorted; empty when none
