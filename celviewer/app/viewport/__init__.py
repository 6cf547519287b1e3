"""The viewport: the camera and the lights seen through it, the pointer's drags, the light
gizmos, the Compare view and how moving frames are reduced."""
