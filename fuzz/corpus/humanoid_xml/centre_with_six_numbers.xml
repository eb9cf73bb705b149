<Humanoid>
<Joint name="a" center="1 2 3 4 5 6"/>
</Humanoid>
