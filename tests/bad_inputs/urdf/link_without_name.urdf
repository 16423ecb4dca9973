<robot name="r">
<link name="base"/>
<link/>
</robot>
