"""Vision in the loop (book Chapter 9, 10.5, 13.7): image Jacobians, the image-based laws, feature
extractors on rendered images, and the feature camera that hands them to a controller."""
