   s :iAML:1.
-.
-   :.%YAM