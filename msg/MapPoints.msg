# The VO map, published per keyframe (thesis 6.3 uses it to predict localisation quality).
Header header                    # frame_id: vision
MapPoint[] points
