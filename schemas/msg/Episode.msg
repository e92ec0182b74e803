# miracle_msgs/msg/Episode: the episode's metadata, published once at t = 0 on /episode.
# The rosbag2 twin of the MCAP channel /episode (miracle.Episode) and metadata record `episode`
# (miracle.episode), plus `tier`, from the dataset's manifest.json, which is authoritative for it.
string episode_id       # file stem: <participant>_S<sss>_T<ttt>
string participant      # keyed pseudonym, p- and 12 lowercase hex digits
uint32 session          # DeFINE session number
uint32 trial            # trial number within the session, 1-based, across blocks
uint32 block            # DeFINE block_num; 0 when unknown
string block_name       # training | test
string tier             # curriculum tier as text (manifest value); empty when none was assigned
float64 duration_s      # seconds from the first to the last kept row
string metadata_json    # the decoded `episode` record as JSON, with "tier" added when one was assigned
