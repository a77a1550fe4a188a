{"dds": "this is JSON"}
