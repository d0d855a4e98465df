# Simulator truth about one device after a step (topic /sim/<role>/truth). Evaluation only:
# perception, exploration and bug detection never read /sim topics.

std_msgs/Header header
# Id of the screen the app shows.
string screen_id
bool crashed
bool frozen
robotest_msgs/TruthWidget[] widgets
# Code coverage so far: covered and total lines and branches of the app.
uint32 lines_covered
uint32 lines_total
uint32 branches_covered
uint32 branches_total
# Ids of the code units first covered since the previous SimTruth on this topic.
string[] covered_ids
